#pragma once
// Our own forward pass of the crop networks (perception/models/README.md, "The detector", step
// 3). OpenCV DNN runs these networks at about 13-20 G multiply-adds per second on one core here,
// and a third of its time goes to the pooling layers: on crops of 24x24 pixels its layers are
// too small for its kernels. CropCnn runs the same layers with the crop's channels innermost,
// each convolution's ReLU and max-pool folded into it, on the CPU's vector units (AVX2 and FMA
// where the CPU has them, portable code otherwise).
//
// Only the family that tools/train_learned_detector.py trains is accepted: the input plus a
// constant, then three times conv 3x3 (padding 1) - ReLU - pooling, then
// flatten (channel-major, as PyTorch) - dense - ReLU - dense to 3 outputs (spot logit, dx, dy).
// The pooling is a 2x2 max-pool of stride 2, or in all three places the anti-aliased pooling of
// CropCnnLayers::blur_pool.
// The learned detector reads a model's layers through OpenCV DNN (readCropCnnLayers), checks at
// load that both passes agree, and uses this one (LearnedDetectorParams::forward).
// OpenCV stays inside the .cpp.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace laserbt::perception {

/// The weights of one crop network, in the ONNX file's own orders.
struct CropCnnLayers {
  struct Conv {
    int inputs = 0;              ///< input channels
    int outputs = 0;             ///< output channels
    std::vector<float> weights;  ///< [outputs][inputs][3][3]
    std::vector<float> bias;     ///< [outputs]
  };
  struct Dense {
    int inputs = 0;
    int outputs = 0;
    std::vector<float> weights;  ///< [outputs][inputs]
    std::vector<float> bias;     ///< [outputs]
  };
  int side = 0;              ///< crop side [px]; a multiple of 8
  float input_shift = 0.0f;  ///< added to every channel value / 255 before the first layer
  /// The poolings are anti-aliased: a 2x2 max-pool of stride 1, then the binomial low-pass
  /// [1 2 1] x [1 2 1] / 16 of stride 2 and padding 1 over each channel (false: a 2x2 max-pool of
  /// stride 2). Both halve the map.
  bool blur_pool = false;
  std::array<Conv, 3> conv;  ///< in order; conv[0].inputs = 3 (B, G, R)
  Dense hidden;              ///< inputs = conv[2].outputs x (side / 8)^2
  Dense head;                ///< outputs = 3
};

/// The layers of the ONNX crop network at `path`, for crops of `side` px, read through OpenCV
/// DNN. std::nullopt when the file holds another kind of network (other layers, order,
/// kernel sizes, strides or paddings); `why` (when given) then says what differs. Throws
/// std::invalid_argument when the file cannot be read as ONNX.
std::optional<CropCnnLayers> readCropCnnLayers(const std::string& path, int side,
                                               std::string* why = nullptr);

/// Which code runs the layers.
enum class CropCnnKernel {
  kAuto,      ///< AVX2 + FMA where the CPU has them, else portable
  kPortable,  ///< plain C++ vectors (what the compiler's baseline instruction set gives)
  kAvx2,      ///< AVX2 + FMA; throws at construction on a CPU without them
};

/// True when this CPU runs CropCnnKernel::kAvx2.
bool cropCnnAvx2Available();

/// A crop network ready to run. Owns its weights (reordered at construction) and its working
/// buffers; forward() allocates only when a batch is larger than every one before.
class CropCnn {
 public:
  /// Throws std::invalid_argument naming the inconsistent value: a side that is not a positive
  /// multiple of 8, weight or bias sizes that do not match the shapes, layers that do not
  /// chain, channel or hidden widths that are not multiples of 8, a head without 3 outputs.
  explicit CropCnn(CropCnnLayers layers, CropCnnKernel kernel = CropCnnKernel::kAuto);

  int side() const { return side_; }
  /// The kernel in use (never kAuto).
  CropCnnKernel kernel() const { return kernel_; }

  /// Runs `n` crops (n >= 0) of side() x side() pixels, B, G, R bytes per pixel, row after row,
  /// crop after crop: `crops` holds n x side() x side() x 3 bytes. Writes n x 3 floats to `out`
  /// (per crop: spot logit, dx, dy [px]), what the ONNX network gives for the crops' values
  /// / 255 in N x 3 x side x side order, up to float rounding.
  void forward(const std::uint8_t* crops, int n, float* out);

 private:
  int side_ = 0;
  bool blur_pool_ = false;
  CropCnnKernel kernel_ = CropCnnKernel::kPortable;
  float input_shift_ = 0.0f;
  std::array<int, 4> channels_{};             // 3, conv outputs
  std::array<std::vector<float>, 3> conv_w_;  // [out / 8][3][3][in][8]
  std::array<std::vector<float>, 3> conv_b_;
  int hidden_in_ = 0, hidden_out_ = 0;
  std::vector<float> hidden_w_;  // [in (row, column, channel order)][out]
  std::vector<float> hidden_b_, head_w_, head_b_;
  std::vector<float> buffer_a_, buffer_b_, rows_, features_;
};

}  // namespace laserbt::perception
