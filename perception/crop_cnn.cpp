#include "perception/crop_cnn.h"

#include "perception/crop_cnn_kernels.h"

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/dnn/all_layers.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <utility>

namespace laserbt::perception {
namespace {

std::string sizesOf(const cv::Mat& m) {
  std::string s = "[";
  for (int i = 0; i < m.dims; ++i) s += (i ? ", " : "") + std::to_string(m.size[i]);
  return s + "]";
}

std::vector<float> floatsOf(const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_32F);
  f = f.reshape(1, 1).clone();
  return std::vector<float>(f.ptr<float>(), f.ptr<float>() + f.total());
}

bool isSizes(const std::vector<std::size_t>& v, std::size_t a, std::size_t b) {
  return v.size() == 2 && v[0] == a && v[1] == b;
}

// Walks the network's layers in order and takes them as the crop-network family, or says
// where the network differs.
class LayerReader {
 public:
  LayerReader(cv::dnn::Net& net, int side) : side_(side) {
    for (const std::string& name : net.getLayerNames()) {
      layers_.push_back(net.getLayer(net.getLayerId(name)));
    }
  }

  std::optional<CropCnnLayers> read(std::string& why) {
    CropCnnLayers l;
    l.side = side_;
    if (side_ <= 0 || side_ % 8 != 0) {
      fail(why, "crop side must be a multiple of 8");
      return std::nullopt;
    }
    skipNoOps();
    if (const auto* p = dynamic_cast<const cv::dnn::PowerLayer*>(peek())) {
      if (p->power != 1.0f || p->scale != 1.0f) {
        fail(why, "an input scale or power");
        return std::nullopt;
      }
      l.input_shift = p->shift;
      ++next_;
    }
    int channels = 3;
    for (std::size_t k = 0; k < l.conv.size(); ++k) {
      CropCnnLayers::Conv& c = l.conv[k];
      if (!conv(c, channels, why) || !relu(why) || !pool(c.outputs, k == 0, l.blur_pool, why)) {
        return std::nullopt;
      }
      channels = c.outputs;
    }
    while (peek() != nullptr && peek()->type == "Flatten") ++next_;
    if (!dense(l.hidden, channels * (side_ / 8) * (side_ / 8), why) || !relu(why) ||
        !dense(l.head, l.hidden.outputs, why)) {
      return std::nullopt;
    }
    skipNoOps();
    if (peek() != nullptr) {
      fail(why, "a layer after the head: " + peek()->type);
      return std::nullopt;
    }
    why.clear();
    return l;
  }

 private:
  const cv::dnn::Layer* peek() const {
    return next_ < layers_.size() ? layers_[next_].get() : nullptr;
  }
  void skipNoOps() {
    while (peek() != nullptr && peek()->type == "Identity") ++next_;
  }
  // Says where the network differs; false, for the layer readers to return.
  bool fail(std::string& why, const std::string& what) const {
    why = what + (peek() != nullptr ? " (at layer '" + peek()->name + "', " + peek()->type + ")"
                                    : std::string());
    return false;
  }

  bool conv(CropCnnLayers::Conv& c, int inputs, std::string& why) {
    const auto* layer = dynamic_cast<const cv::dnn::ConvolutionLayer*>(peek());
    if (layer == nullptr) return fail(why, "not a convolution where one belongs");
    if (!isSizes(layer->kernel_size, 3, 3) || !isSizes(layer->strides, 1, 1) ||
        !isSizes(layer->pads_begin, 1, 1) || !isSizes(layer->pads_end, 1, 1) ||
        !isSizes(layer->dilations, 1, 1) || layer->blobs.empty()) {
      return fail(why, "a convolution that is not 3x3, stride 1, padding 1");
    }
    const cv::Mat& w = layer->blobs[0];
    if (w.dims != 4 || w.size[1] != inputs || w.size[2] != 3 || w.size[3] != 3) {
      return fail(why, "convolution weights " + sizesOf(w) + " for " + std::to_string(inputs) +
                           " input channels");
    }
    take(*layer, inputs, c);
    return true;
  }

  // The layer's weights and bias (zeros when it has none); moves past the layer.
  template <typename Into>
  void take(const cv::dnn::Layer& layer, int inputs, Into& into) {
    into.inputs = inputs;
    into.outputs = layer.blobs[0].size[0];
    into.weights = floatsOf(layer.blobs[0]);
    into.bias = layer.blobs.size() > 1 ? floatsOf(layer.blobs[1])
                                       : std::vector<float>(static_cast<std::size_t>(into.outputs));
    ++next_;
  }

  bool relu(std::string& why) {
    const auto* layer = dynamic_cast<const cv::dnn::ReLULayer*>(peek());
    if (layer == nullptr || layer->negativeSlope != 0.0f) return fail(why, "not a plain ReLU");
    ++next_;
    return true;
  }

  // A 2x2 max-pool of stride 2, or the anti-aliased pooling: a 2x2 max-pool of stride 1, then
  // the binomial low-pass (lowPass). `blur` says which; the first pooling sets it, and the
  // others must be of the same kind.
  bool pool(int channels, bool first, bool& blur, std::string& why) {
    const auto* layer = dynamic_cast<const cv::dnn::PoolingLayer*>(peek());
    // OpenCV's pooling kinds are not public; 0 is max (its first), as its ONNX importer sets it.
    constexpr int kOpenCvMaxPooling = 0;
    const auto zeros = [](const std::vector<std::size_t>& v) {
      return std::all_of(v.begin(), v.end(), [](std::size_t p) { return p == 0; });
    };
    if (layer == nullptr || layer->type != kOpenCvMaxPooling || layer->globalPooling ||
        !isSizes(layer->kernel_size, 2, 2) || !zeros(layer->pads_begin) ||
        !zeros(layer->pads_end) ||
        !(isSizes(layer->strides, 2, 2) || isSizes(layer->strides, 1, 1))) {
      return fail(why, "not a 2x2 max-pool of stride 2 (or of stride 1 before a low-pass)");
    }
    const bool anti_aliased = isSizes(layer->strides, 1, 1);
    if (!first && anti_aliased != blur) return fail(why, "poolings of two kinds");
    blur = anti_aliased;
    ++next_;
    return !blur || lowPass(channels, why);
  }

  // The fixed low-pass of the anti-aliased pooling: a depthwise 3x3 convolution of stride 2 and
  // padding 1 whose every kernel is [1 2 1] x [1 2 1] / 16, without a bias.
  bool lowPass(int channels, std::string& why) {
    const auto* layer = dynamic_cast<const cv::dnn::ConvolutionLayer*>(peek());
    const std::string what =
        "a max-pool of stride 1 not followed by the binomial 3x3 low-pass "
        "of stride 2 over each of its " +
        std::to_string(channels) + " channels";
    if (layer == nullptr || !isSizes(layer->kernel_size, 3, 3) || !isSizes(layer->strides, 2, 2) ||
        !isSizes(layer->pads_begin, 1, 1) || !isSizes(layer->pads_end, 1, 1) ||
        !isSizes(layer->dilations, 1, 1) || layer->blobs.empty()) {
      return fail(why, what);
    }
    const cv::Mat& w = layer->blobs[0];
    if (w.dims != 4 || w.size[0] != channels || w.size[1] != 1 || w.size[2] != 3 ||
        w.size[3] != 3) {
      return fail(why, what + " (weights " + sizesOf(w) + ")");
    }
    const std::vector<float> weights = floatsOf(w);
    constexpr std::array<float, 3> k = {1.0f, 2.0f, 1.0f};
    for (std::size_t i = 0; i < weights.size(); ++i) {
      const float want = k[i % 9 / 3] * k[i % 3] / 16.0f;
      if (std::abs(weights[i] - want) > 1e-6f) return fail(why, what + " (other weights)");
    }
    if (layer->blobs.size() > 1) {
      const std::vector<float> bias = floatsOf(layer->blobs[1]);
      if (std::any_of(bias.begin(), bias.end(), [](float b) { return b != 0.0f; })) {
        return fail(why, what + " (a bias)");
      }
    }
    ++next_;
    return true;
  }

  bool dense(CropCnnLayers::Dense& d, int inputs, std::string& why) {
    const auto* layer = dynamic_cast<const cv::dnn::InnerProductLayer*>(peek());
    if (layer == nullptr || layer->blobs.empty()) return fail(why, "not a dense layer");
    const cv::Mat& w = layer->blobs[0];
    if (w.dims != 2 || w.size[1] != inputs) {
      return fail(why,
                  "dense weights " + sizesOf(w) + " for " + std::to_string(inputs) + " inputs");
    }
    take(*layer, inputs, d);
    return true;
  }

  int side_;
  std::vector<cv::Ptr<cv::dnn::Layer>> layers_;
  std::size_t next_ = 0;
};

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("crop network: " + what);
}

void checkSize(const std::vector<float>& v, std::size_t expected, const std::string& what) {
  if (v.size() != expected) {
    bad(what + " has " + std::to_string(v.size()) + " values, expected " +
        std::to_string(expected));
  }
}

}  // namespace

std::optional<CropCnnLayers> readCropCnnLayers(const std::string& path, int side,
                                               std::string* why) {
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("crop network: '" + path + "' is not a readable ONNX model " +
                                "(OpenCV: " + e.msg + ")");
  }
  std::string reason;
  std::optional<CropCnnLayers> layers = LayerReader(net, side).read(reason);
  if (why != nullptr) *why = reason;
  return layers;
}

bool cropCnnAvx2Available() {
#if defined(__x86_64__) || defined(__i386__)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

CropCnn::CropCnn(CropCnnLayers layers, CropCnnKernel kernel) {
  if (layers.side <= 0 || layers.side % 8 != 0) {
    bad("crop side must be a positive multiple of 8, got " + std::to_string(layers.side));
  }
  if (kernel == CropCnnKernel::kAvx2 && !cropCnnAvx2Available()) {
    bad("the AVX2 kernel was asked for on a CPU without AVX2 and FMA");
  }
  kernel_ = kernel == CropCnnKernel::kAuto
                ? (cropCnnAvx2Available() ? CropCnnKernel::kAvx2 : CropCnnKernel::kPortable)
                : kernel;
  side_ = layers.side;
  blur_pool_ = layers.blur_pool;
  input_shift_ = layers.input_shift;
  channels_[0] = 3;
  for (std::size_t k = 0; k < 3; ++k) {
    const CropCnnLayers::Conv& c = layers.conv[k];
    const std::string name = "convolution " + std::to_string(k + 1);
    if (c.inputs != channels_[k]) {
      bad(name + " takes " + std::to_string(c.inputs) + " channels, the layer before gives " +
          std::to_string(channels_[k]));
    }
    if (c.outputs <= 0 || c.outputs % 8 != 0) {
      bad(name + " has " + std::to_string(c.outputs) + " output channels, not a multiple of 8");
    }
    checkSize(c.weights, static_cast<std::size_t>(c.outputs) * c.inputs * 9, name + " weights");
    checkSize(c.bias, static_cast<std::size_t>(c.outputs), name + " bias");
    channels_[k + 1] = c.outputs;
    // [out][in][dy][dx] -> [out / 8][dy][dx][in][out % 8]
    std::vector<float>& w = conv_w_[k];
    w.assign(c.weights.size(), 0.0f);
    for (int o = 0; o < c.outputs; ++o) {
      for (int i = 0; i < c.inputs; ++i) {
        for (int t = 0; t < 9; ++t) {
          const std::size_t dst =
              ((static_cast<std::size_t>(o / 8) * 9 + t) * c.inputs + i) * 8 + o % 8;
          w[dst] = c.weights[(static_cast<std::size_t>(o) * c.inputs + i) * 9 + t];
        }
      }
    }
    conv_b_[k] = c.bias;
  }
  const int q = side_ / 8;
  const int last = channels_[3];
  hidden_in_ = last * q * q;
  const CropCnnLayers::Dense& h = layers.hidden;
  if (h.inputs != hidden_in_) {
    bad("the dense layer takes " + std::to_string(h.inputs) + " inputs, the convolutions give " +
        std::to_string(hidden_in_));
  }
  if (h.outputs <= 0 || h.outputs % 8 != 0) {
    bad("the dense layer has " + std::to_string(h.outputs) + " outputs, not a multiple of 8");
  }
  checkSize(h.weights, static_cast<std::size_t>(h.outputs) * h.inputs, "dense weights");
  checkSize(h.bias, static_cast<std::size_t>(h.outputs), "dense bias");
  hidden_out_ = h.outputs;
  // ONNX flattens channel-major (c, y, x); the kernels keep channels innermost (y, x, c).
  hidden_w_.assign(h.weights.size(), 0.0f);
  for (int o = 0; o < h.outputs; ++o) {
    for (int c = 0; c < last; ++c) {
      for (int p = 0; p < q * q; ++p) {
        const std::size_t from =
            static_cast<std::size_t>(o) * h.inputs + static_cast<std::size_t>(c) * q * q + p;
        const std::size_t to = (static_cast<std::size_t>(p) * last + c) * h.outputs + o;
        hidden_w_[to] = h.weights[from];
      }
    }
  }
  hidden_b_ = h.bias;
  const CropCnnLayers::Dense& head = layers.head;
  if (head.inputs != hidden_out_ || head.outputs != 3) {
    bad("the head must take the dense layer's " + std::to_string(hidden_out_) +
        " values to 3 outputs, got " + std::to_string(head.inputs) + " -> " +
        std::to_string(head.outputs));
  }
  checkSize(head.weights, static_cast<std::size_t>(3) * head.inputs, "head weights");
  checkSize(head.bias, 3, "head bias");
  head_w_ = head.weights;
  head_b_ = head.bias;
  // One crop at a time: padded inputs of the three convolutions, the two-row scratch, the
  // last pooled map and the hidden layer. Zero borders are set here and never written again.
  const auto padded = [](int s, int ch) { return static_cast<std::size_t>(s + 2) * (s + 2) * ch; };
  buffer_a_.assign(padded(side_, 3) + padded(side_ / 4, channels_[2]), 0.0f);
  buffer_b_.assign(padded(side_ / 2, channels_[1]), 0.0f);
  // Scratch of the kernels: two rows of a convolution's output, or with the anti-aliased
  // pooling its whole map and the map low-passed along the rows (crop_cnn_kernels.h).
  std::size_t scratch = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t s = static_cast<std::size_t>(side_ >> k);
    const std::size_t c = static_cast<std::size_t>(channels_[k + 1]);
    scratch = std::max(scratch, blur_pool_ ? (s * s + (s - 1) * (s / 2)) * c : 2 * s * c);
  }
  rows_.assign(scratch, 0.0f);
  features_.assign(static_cast<std::size_t>(hidden_in_) + hidden_out_, 0.0f);
}

void CropCnn::forward(const std::uint8_t* crops, int n, float* out) {
  namespace k = crop_cnn_kernels;
  const bool avx2 = kernel_ == CropCnnKernel::kAvx2;
  const auto conv = blur_pool_
                        ? (avx2 ? &k::avx2::convReluBlurPool : &k::portable::convReluBlurPool)
                        : (avx2 ? &k::avx2::convReluPool : &k::portable::convReluPool);
  const auto dense = avx2 ? &k::avx2::dense : &k::portable::dense;
  const int s = side_;
  float* in0 = buffer_a_.data();
  float* in1 = buffer_b_.data();
  float* in2 = buffer_a_.data() + static_cast<std::size_t>(s + 2) * (s + 2) * 3;
  float* pooled = features_.data();
  float* hidden = features_.data() + hidden_in_;
  const std::size_t crop_bytes = static_cast<std::size_t>(s) * s * 3;
  for (int i = 0; i < n; ++i) {
    // The network's input is each byte / 255 (as the blob OpenCV DNN is given) plus the shift.
    const std::uint8_t* crop = crops + static_cast<std::size_t>(i) * crop_bytes;
    for (int y = 0; y < s; ++y) {
      float* dst = in0 + (static_cast<std::size_t>(y + 1) * (s + 2) + 1) * 3;
      const std::uint8_t* src = crop + static_cast<std::size_t>(y) * s * 3;
      for (int x = 0; x < 3 * s; ++x) dst[x] = src[x] * (1.0f / 255.0f) + input_shift_;
    }
    conv(in0, s, s, 3, conv_w_[0].data(), conv_b_[0].data(), channels_[1], rows_.data(), in1, 1);
    conv(in1, s / 2, s / 2, channels_[1], conv_w_[1].data(), conv_b_[1].data(), channels_[2],
         rows_.data(), in2, 1);
    conv(in2, s / 4, s / 4, channels_[2], conv_w_[2].data(), conv_b_[2].data(), channels_[3],
         rows_.data(), pooled, 0);
    dense(pooled, hidden_in_, hidden_w_.data(), hidden_b_.data(), hidden_out_, true, hidden);
    float* o = out + static_cast<std::size_t>(i) * 3;
    for (int j = 0; j < 3; ++j) {
      float sum = head_b_[static_cast<std::size_t>(j)];
      const float* w = head_w_.data() + static_cast<std::size_t>(j) * hidden_out_;
      for (int h = 0; h < hidden_out_; ++h) sum += w[h] * hidden[h];
      o[j] = sum;
    }
  }
}

}  // namespace laserbt::perception
