// Tests of CropCnn (perception/crop_cnn.h): the forward pass against OpenCV DNN on the checked-in
// models, the two kernels against each other, the layer reader, the constructor's checks, and
// small networks whose outputs are worked out by hand (layouts checked without OpenCV).
#include "perception/crop_cnn.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "tests/error_message.h"

namespace laserbt::perception {
namespace {

using laserbt::test_support::errorOf;
using ::testing::HasSubstr;

const std::string kModels = LASERBT_PERCEPTION_MODELS_DIR;

struct Model {
  const char* name;  // for test names
  std::string path;
  int side;
};

const std::array<Model, 2> kShippedModels = {{
    {"Spot24", kModels + "/spot_crop_cnn.onnx", 24},
    {"Spot32", kModels + "/spot_crop_cnn32.onnx", 32},
}};

// A network with anti-aliased pooling (tests/perception/data/README.md).
const Model kAntiAliasedModel = {
    "AntiAliased", std::string(LASERBT_PERCEPTION_TEST_DATA_DIR) + "/anti_aliased_crop_cnn.onnx",
    24};

using Crop = std::vector<std::uint8_t>;

// The layers of a model that must be of the crop-network family.
CropCnnLayers layersOf(const Model& m) {
  std::string why;
  std::optional<CropCnnLayers> layers = readCropCnnLayers(m.path, m.side, &why);
  if (!layers) throw std::runtime_error(m.path + " is not a crop network: " + why);
  return *layers;
}

// The kernels this CPU runs.
std::vector<CropCnnKernel> availableKernels() {
  std::vector<CropCnnKernel> k = {CropCnnKernel::kPortable};
  if (cropCnnAvx2Available()) k.push_back(CropCnnKernel::kAvx2);
  return k;
}

const char* kernelName(CropCnnKernel k) {
  switch (k) {
    case CropCnnKernel::kAuto:
      return "Auto";
    case CropCnnKernel::kPortable:
      return "Portable";
    case CropCnnKernel::kAvx2:
      return "Avx2";
  }
  return "?";
}

Crop flatCrop(int side, std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  Crop c(static_cast<std::size_t>(side) * side * 3);
  for (std::size_t i = 0; i < c.size(); i += 3) {
    c[i] = b;
    c[i + 1] = g;
    c[i + 2] = r;
  }
  return c;
}

// A bright red 3x3 dot centred at (cx, cy) [px].
void drawRedDot(Crop& c, int side, int cx, int cy) {
  for (int y = cy - 1; y <= cy + 1; ++y) {
    for (int x = cx - 1; x <= cx + 1; ++x) {
      if (x < 0 || y < 0 || x >= side || y >= side) continue;
      std::uint8_t* p = &c[3 * (static_cast<std::size_t>(y) * side + x)];
      p[0] = 0;
      p[1] = 0;
      p[2] = 255;
    }
  }
}

// Twenty crops: flat ones, red dots on grey, uniform random bytes, noisy grey with a dot.
std::vector<Crop> testCrops(int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<Crop> crops;
  crops.push_back(flatCrop(side, 0, 0, 0));
  crops.push_back(flatCrop(side, 128, 128, 128));
  crops.push_back(flatCrop(side, 255, 255, 255));
  crops.push_back(flatCrop(side, 255, 0, 0));  // blue only: B is the first byte and channel
  crops.push_back(flatCrop(side, 0, 0, 255));  // red only
  Crop dot = flatCrop(side, 128, 128, 128);
  drawRedDot(dot, side, side / 2, side / 2);
  crops.push_back(dot);
  Crop off = flatCrop(side, 128, 128, 128);
  drawRedDot(off, side, side / 2 + 3, side / 2 - 2);
  crops.push_back(off);
  while (crops.size() < 13) {
    Crop c(static_cast<std::size_t>(side) * side * 3);
    for (std::uint8_t& v : c) v = static_cast<std::uint8_t>(byte(rng));
    crops.push_back(c);
  }
  std::uniform_int_distribution<int> noise(-20, 20);
  std::uniform_int_distribution<int> at(1, side - 2);
  while (crops.size() < 20) {
    Crop c(static_cast<std::size_t>(side) * side * 3);
    for (std::uint8_t& v : c) v = static_cast<std::uint8_t>(100 + noise(rng));
    drawRedDot(c, side, at(rng), at(rng));
    crops.push_back(c);
  }
  return crops;
}

Crop concat(const std::vector<Crop>& crops) {
  Crop all;
  for (const Crop& c : crops) all.insert(all.end(), c.begin(), c.end());
  return all;
}

std::vector<float> runCropCnn(CropCnn& cnn, const std::vector<Crop>& crops) {
  const Crop bytes = concat(crops);
  std::vector<float> out(3 * crops.size());
  cnn.forward(bytes.data(), static_cast<int>(crops.size()), out.data());
  return out;
}

// What OpenCV DNN gives for the crops: an N x 3 x side x side blob of byte / 255, channels
// B, G, R in the bytes' order.
std::vector<float> runOpenCv(const Model& m, const std::vector<Crop>& crops) {
  cv::dnn::Net net = cv::dnn::readNetFromONNX(m.path);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  const int s = m.side;
  const int sizes[] = {static_cast<int>(crops.size()), 3, s, s};
  cv::Mat blob(4, sizes, CV_32F);
  float* b = blob.ptr<float>();
  for (std::size_t i = 0; i < crops.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      for (int y = 0; y < s; ++y) {
        for (int x = 0; x < s; ++x) {
          b[((i * 3 + c) * s + y) * s + x] =
              crops[i][(static_cast<std::size_t>(y) * s + x) * 3 + c] / 255.0f;
        }
      }
    }
  }
  net.setInput(blob);
  cv::Mat out = net.forward();
  out = out.reshape(1, 1).clone();
  if (out.total() != 3 * crops.size()) {
    throw std::runtime_error("OpenCV DNN gave " + std::to_string(out.total()) + " values");
  }
  return std::vector<float>(out.ptr<float>(), out.ptr<float>() + out.total());
}

bool near(float got, float want, float abs_tol, float rel_tol) {
  return std::abs(got - want) <= abs_tol + rel_tol * std::abs(want);
}

void expectAllNear(const std::vector<float>& got, const std::vector<float>& want, float abs_tol,
                   float rel_tol) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(near(got[i], want[i], abs_tol, rel_tol))
        << "crop " << i / 3 << " output " << i % 3 << ": " << got[i] << " vs " << want[i];
  }
}

// ---------------------------------------------------------------------------------------------
// The shipped models, each kernel, against OpenCV DNN.

class CropCnnOnShippedModel
    : public ::testing::TestWithParam<std::tuple<std::size_t, CropCnnKernel>> {
 protected:
  void SetUp() override {
    if (kernel() == CropCnnKernel::kAvx2 && !cropCnnAvx2Available()) {
      GTEST_SKIP() << "this CPU has no AVX2 and FMA";
    }
  }
  const Model& model() const { return kShippedModels[std::get<0>(GetParam())]; }
  CropCnnKernel kernel() const { return std::get<1>(GetParam()); }
};

TEST_P(CropCnnOnShippedModel, MatchesOpenCvDnnOnTwentyCrops) {
  CropCnn cnn(layersOf(model()), kernel());
  ASSERT_EQ(cnn.kernel(), kernel());
  ASSERT_EQ(cnn.side(), model().side);
  const std::vector<Crop> crops = testCrops(model().side, 11);
  ASSERT_EQ(crops.size(), 20u);
  expectAllNear(runCropCnn(cnn, crops), runOpenCv(model(), crops), 1e-4f, 1e-4f);
}

TEST_P(CropCnnOnShippedModel, MatchesOpenCvDnnOnOneCrop) {
  CropCnn cnn(layersOf(model()), kernel());
  for (std::size_t k : {std::size_t{5}, std::size_t{9}}) {  // the centred dot, a random crop
    const std::vector<Crop> one = {testCrops(model().side, 12)[k]};
    expectAllNear(runCropCnn(cnn, one), runOpenCv(model(), one), 1e-4f, 1e-4f);
  }
}

TEST_P(CropCnnOnShippedModel, EachCropInABatchGivesWhatItGivesAlone) {
  CropCnn cnn(layersOf(model()), kernel());
  std::vector<Crop> crops = testCrops(model().side, 13);
  const std::vector<float> batch = runCropCnn(cnn, crops);
  // The crops give different outputs, so a crop's output given for another would show.
  for (std::size_t i = 0; i < crops.size(); ++i) {
    for (std::size_t j = i + 1; j < crops.size(); ++j) {
      const bool same = near(batch[3 * i], batch[3 * j], 1e-3f, 0.0f) &&
                        near(batch[3 * i + 1], batch[3 * j + 1], 1e-3f, 0.0f) &&
                        near(batch[3 * i + 2], batch[3 * j + 2], 1e-3f, 0.0f);
      EXPECT_FALSE(same) << "crops " << i << " and " << j << " give the same outputs";
    }
  }
  for (std::size_t i = 0; i < crops.size(); ++i) {
    const std::vector<float> alone = runCropCnn(cnn, {crops[i]});
    for (int j = 0; j < 3; ++j) {
      EXPECT_FLOAT_EQ(batch[3 * i + j], alone[j]) << "crop " << i << " output " << j;
    }
  }
  // The same crops in reverse order, after the single ones: the same outputs, reversed.
  std::reverse(crops.begin(), crops.end());
  const std::vector<float> reversed = runCropCnn(cnn, crops);
  for (std::size_t i = 0; i < crops.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_FLOAT_EQ(reversed[3 * (crops.size() - 1 - i) + j], batch[3 * i + j])
          << "crop " << i << " output " << j;
    }
  }
}

TEST_P(CropCnnOnShippedModel, ZeroCropsWriteNothing) {
  CropCnn cnn(layersOf(model()), kernel());
  constexpr float kSentinel = -12345.5f;
  std::vector<float> out(9, kSentinel);
  const Crop bytes = concat(testCrops(model().side, 14));
  cnn.forward(bytes.data(), 0, out.data());
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i], kSentinel) << "value " << i;
  cnn.forward(nullptr, 0, nullptr);  // nothing is read or written
}

TEST_P(CropCnnOnShippedModel, WritesThreeFloatsPerCropAndNoMore) {
  CropCnn cnn(layersOf(model()), kernel());
  constexpr float kSentinel = -12345.5f;
  std::vector<float> out(12, kSentinel);
  const Crop bytes = concat(testCrops(model().side, 15));
  cnn.forward(bytes.data(), 2, out.data());
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NE(out[i], kSentinel) << "value " << i;
  for (std::size_t i = 6; i < out.size(); ++i) EXPECT_EQ(out[i], kSentinel) << "value " << i;
}

INSTANTIATE_TEST_SUITE_P(
    Models, CropCnnOnShippedModel,
    ::testing::Combine(::testing::Values(std::size_t{0}, std::size_t{1}),
                       ::testing::Values(CropCnnKernel::kPortable, CropCnnKernel::kAvx2)),
    [](const ::testing::TestParamInfo<std::tuple<std::size_t, CropCnnKernel>>& info) {
      return std::string(kShippedModels[std::get<0>(info.param)].name) +
             kernelName(std::get<1>(info.param));
    });

TEST(CropCnnKernels, PortableAndAvx2Agree) {
  if (!cropCnnAvx2Available()) GTEST_SKIP() << "this CPU has no AVX2 and FMA";
  for (const Model& m : kShippedModels) {
    SCOPED_TRACE(m.name);
    CropCnn portable(layersOf(m), CropCnnKernel::kPortable);
    CropCnn avx2(layersOf(m), CropCnnKernel::kAvx2);
    std::vector<Crop> crops = testCrops(m.side, 21);
    for (const Crop& c : testCrops(m.side, 22)) crops.push_back(c);
    expectAllNear(runCropCnn(avx2, crops), runCropCnn(portable, crops), 1e-4f, 0.0f);
  }
}

TEST(CropCnnKernels, AutoPicksAvx2WhereTheCpuHasIt) {
  const CropCnn cnn(layersOf(kShippedModels[0]));
  EXPECT_EQ(cnn.kernel(), cropCnnAvx2Available() ? CropCnnKernel::kAvx2 : CropCnnKernel::kPortable);
}

TEST(CropCnnKernels, Avx2OnACpuWithoutItThrows) {
  if (cropCnnAvx2Available()) GTEST_SKIP() << "this CPU has AVX2 and FMA";
  EXPECT_EQ(errorOf([] { CropCnn cnn(layersOf(kShippedModels[0]), CropCnnKernel::kAvx2); }),
            "crop network: the AVX2 kernel was asked for on a CPU without AVX2 and FMA");
}

// ---------------------------------------------------------------------------------------------
// readCropCnnLayers.

TEST(ReadCropCnnLayers, ShippedModelsHaveTheTrainedShapes) {
  for (const Model& m : kShippedModels) {
    SCOPED_TRACE(m.name);
    std::string why = "not cleared";
    const std::optional<CropCnnLayers> l = readCropCnnLayers(m.path, m.side, &why);
    ASSERT_TRUE(l.has_value()) << why;
    EXPECT_EQ(why, "");
    EXPECT_EQ(l->side, m.side);
    EXPECT_FLOAT_EQ(l->input_shift, -0.5f);
    const std::array<int, 4> widths = {3, 16, 32, 48};
    for (std::size_t k = 0; k < 3; ++k) {
      SCOPED_TRACE("convolution " + std::to_string(k + 1));
      const CropCnnLayers::Conv& c = l->conv[k];
      EXPECT_EQ(c.inputs, widths[k]);
      EXPECT_EQ(c.outputs, widths[k + 1]);
      EXPECT_EQ(c.weights.size(), static_cast<std::size_t>(widths[k + 1]) * widths[k] * 9);
      EXPECT_EQ(c.bias.size(), static_cast<std::size_t>(widths[k + 1]));
    }
    const int q = m.side / 8;
    EXPECT_EQ(l->hidden.inputs, 48 * q * q);
    EXPECT_EQ(l->hidden.outputs, 64);
    EXPECT_EQ(l->hidden.weights.size(), static_cast<std::size_t>(64) * 48 * q * q);
    EXPECT_EQ(l->hidden.bias.size(), 64u);
    EXPECT_EQ(l->head.inputs, 64);
    EXPECT_EQ(l->head.outputs, 3);
    EXPECT_EQ(l->head.weights.size(), 3u * 64u);
    EXPECT_EQ(l->head.bias.size(), 3u);
  }
}

TEST(ReadCropCnnLayers, ModelReadForAnotherSideIsNotThisNetwork) {
  std::string why;
  EXPECT_FALSE(readCropCnnLayers(kShippedModels[0].path, 32, &why).has_value());
  EXPECT_THAT(why, HasSubstr("dense weights [64, 432] for 768 inputs"));
  why.clear();
  EXPECT_FALSE(readCropCnnLayers(kShippedModels[0].path, 20, &why).has_value());
  EXPECT_THAT(why, HasSubstr("crop side must be a multiple of 8"));
}

TEST(ReadCropCnnLayers, FileThatIsNotOnnxThrowsNamingThePath) {
  const std::string path = ::testing::TempDir() + "/crop_cnn_test_not_onnx.onnx";
  {
    std::ofstream f(path, std::ios::binary);
    std::mt19937 rng(31);
    f << "this is not a protobuf\n";
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>(rng() & 0xff));
  }
  const std::string e = errorOf([&] { readCropCnnLayers(path, 24); });
  std::filesystem::remove(path);
  EXPECT_THAT(e, HasSubstr("crop network: '" + path + "' is not a readable ONNX model"));
}

TEST(ReadCropCnnLayers, MissingFileThrowsNamingThePath) {
  const std::string path = ::testing::TempDir() + "/crop_cnn_test_no_such_file.onnx";
  std::filesystem::remove(path);
  EXPECT_THAT(errorOf([&] { readCropCnnLayers(path, 24); }),
              HasSubstr("crop network: '" + path + "' is not a readable ONNX model"));
}

TEST(ReadCropCnnLayers, AnotherNetworkIsNulloptWithAReason) {
  const std::string path = kModels + "/tiny_yolov5_layout.onnx";
  std::string why;
  EXPECT_FALSE(readCropCnnLayers(path, 24, &why).has_value());
  EXPECT_NE(why, "");
  // Its first layer is a convolution unlike ours; the reason is about that one.
  EXPECT_THAT(why, HasSubstr("convolution"));
  EXPECT_FALSE(readCropCnnLayers(path, 24).has_value());  // no reason asked for
}

// The shipped 24 px model without its last layer (the head): the graph's last node is dropped
// and the node before it renamed to give the graph's output. Protocol buffer fields are
// (key varint, then for length-delimited ones a length varint and the bytes).
struct ProtoField {
  std::uint64_t number = 0;
  std::string raw;      // the whole field as written
  std::string payload;  // a length-delimited field's bytes
};

std::uint64_t readVarint(const std::string& b, std::size_t& i) {
  std::uint64_t v = 0;
  for (int shift = 0; i < b.size(); shift += 7) {
    const auto c = static_cast<unsigned char>(b[i++]);
    v |= static_cast<std::uint64_t>(c & 0x7f) << shift;
    if (c < 0x80) return v;
  }
  throw std::runtime_error("truncated varint");
}

std::string varint(std::uint64_t v) {
  std::string s;
  for (; v >= 0x80; v >>= 7) s += static_cast<char>((v & 0x7f) | 0x80);
  return s + static_cast<char>(v);
}

std::vector<ProtoField> protoFields(const std::string& b) {
  std::vector<ProtoField> fields;
  for (std::size_t i = 0; i < b.size();) {
    const std::size_t start = i;
    const std::uint64_t key = readVarint(b, i);
    ProtoField f;
    f.number = key >> 3;
    switch (key & 7) {
      case 0:
        readVarint(b, i);
        break;
      case 1:
        i += 8;
        break;
      case 5:
        i += 4;
        break;
      case 2: {
        const std::uint64_t n = readVarint(b, i);
        f.payload = b.substr(i, n);
        i += n;
        break;
      }
      default:
        throw std::runtime_error("unexpected protobuf wire type");
    }
    if (i > b.size()) throw std::runtime_error("truncated protobuf field");
    f.raw = b.substr(start, i - start);
    fields.push_back(std::move(f));
  }
  return fields;
}

std::string lengthDelimited(std::uint64_t number, const std::string& payload) {
  return varint(number << 3 | 2) + varint(payload.size()) + payload;
}

std::string writeModelWithoutHead(const std::string& path) {
  std::ifstream in(kShippedModels[0].path, std::ios::binary);
  const std::string model((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  constexpr std::uint64_t kGraph = 7, kNode = 1, kNodeOutput = 2, kGraphOutput = 12;
  std::string out;
  for (const ProtoField& f : protoFields(model)) {
    if (f.number != kGraph) {
      out += f.raw;
      continue;
    }
    const std::vector<ProtoField> graph = protoFields(f.payload);
    std::size_t last = 0, before = 0;
    std::string output_name;
    for (std::size_t k = 0; k < graph.size(); ++k) {
      if (graph[k].number == kNode) {
        before = last;
        last = k;
      }
      if (graph[k].number == kGraphOutput) output_name = protoFields(graph[k].payload)[0].payload;
    }
    std::string g;
    for (std::size_t k = 0; k < graph.size(); ++k) {
      if (k == last) continue;
      if (k != before) {
        g += graph[k].raw;
        continue;
      }
      std::string node;
      for (const ProtoField& nf : protoFields(graph[k].payload)) {
        node += nf.number == kNodeOutput ? lengthDelimited(kNodeOutput, output_name) : nf.raw;
      }
      g += lengthDelimited(kNode, node);
    }
    out += lengthDelimited(kGraph, g);
  }
  std::ofstream(path, std::ios::binary) << out;
  return path;
}

TEST(ReadCropCnnLayers, NetworkWithoutTheHeadIsNullopt) {
  const std::string path =
      writeModelWithoutHead(::testing::TempDir() + "/crop_cnn_test_without_head.onnx");
  // OpenCV reads it, and it ends where the head belongs: the dense layer's ReLU gives out.
  cv::dnn::Net net = cv::dnn::readNetFromONNX(path);
  net.setInput(cv::Mat(std::vector<int>{1, 3, 24, 24}, CV_32F, cv::Scalar(0.5)));
  EXPECT_EQ(net.forward().total(), 64u);
  std::string why;
  const std::optional<CropCnnLayers> l = readCropCnnLayers(path, 24, &why);
  std::filesystem::remove(path);
  EXPECT_FALSE(l.has_value()) << "head " << l->head.inputs << " -> " << l->head.outputs;
  EXPECT_THAT(why, HasSubstr("not a dense layer"));
}

// ---------------------------------------------------------------------------------------------
// The constructor's checks, each on the shipped 24 px model's layers with one value broken.

std::string constructionError(const std::function<void(CropCnnLayers&)>& breakIt) {
  CropCnnLayers l = layersOf(kShippedModels[0]);
  breakIt(l);
  return errorOf([&] { CropCnn cnn(std::move(l), CropCnnKernel::kPortable); });
}

TEST(CropCnnConstructor, TakesTheShippedLayersUnchanged) {
  EXPECT_EQ(constructionError([](CropCnnLayers&) {}), "");
}

TEST(CropCnnConstructor, SideNotAPositiveMultipleOfEight) {
  for (int side : {20, 0, -8, 4}) {
    EXPECT_EQ(
        constructionError([side](CropCnnLayers& l) { l.side = side; }),
        "crop network: crop side must be a positive multiple of 8, got " + std::to_string(side));
  }
}

TEST(CropCnnConstructor, ConvOutputsNotAMultipleOfEight) {
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.conv[1].outputs = 12; }),
            "crop network: convolution 2 has 12 output channels, not a multiple of 8");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.conv[2].outputs = 0; }),
            "crop network: convolution 3 has 0 output channels, not a multiple of 8");
}

TEST(CropCnnConstructor, ConvInputsThatDoNotChain) {
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.conv[0].inputs = 1; }),
            "crop network: convolution 1 takes 1 channels, the layer before gives 3");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.conv[1].inputs = 8; }),
            "crop network: convolution 2 takes 8 channels, the layer before gives 16");
}

TEST(CropCnnConstructor, WeightOrBiasOfTheWrongSize) {
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.conv[0].weights.pop_back(); }),
            "crop network: convolution 1 weights has 431 values, expected 432");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.conv[2].weights.push_back(0.0f); }),
            "crop network: convolution 3 weights has 13825 values, expected 13824");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.conv[1].bias.resize(8); }),
            "crop network: convolution 2 bias has 8 values, expected 32");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.hidden.weights.resize(100); }),
            "crop network: dense weights has 100 values, expected 27648");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.hidden.bias.clear(); }),
            "crop network: dense bias has 0 values, expected 64");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.head.weights.pop_back(); }),
            "crop network: head weights has 191 values, expected 192");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.head.bias.push_back(0.0f); }),
            "crop network: head bias has 4 values, expected 3");
}

TEST(CropCnnConstructor, DenseInputsThatDoNotMatchTheConvolutions) {
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.hidden.inputs = 431; }),
            "crop network: the dense layer takes 431 inputs, the convolutions give 432");
  // The 24 px layers for 32 px crops: the last map is 4 x 4, not 3 x 3.
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.side = 32; }),
            "crop network: the dense layer takes 432 inputs, the convolutions give 768");
}

TEST(CropCnnConstructor, DenseOutputsNotAMultipleOfEight) {
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.hidden.outputs = 60; }),
            "crop network: the dense layer has 60 outputs, not a multiple of 8");
}

TEST(CropCnnConstructor, HeadWithoutThreeOutputsOrNotTakingTheDenseLayer) {
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.head.outputs = 4; }),
            "crop network: the head must take the dense layer's 64 values to 3 outputs, got "
            "64 -> 4");
  EXPECT_EQ(constructionError([](CropCnnLayers& l) { l.head.inputs = 63; }),
            "crop network: the head must take the dense layer's 64 values to 3 outputs, got "
            "63 -> 3");
}

// ---------------------------------------------------------------------------------------------
// Networks worked out by hand: every convolution passes one input channel through at one tap,
// so the last map holds maxima of the input over 8 x 8 pixel blocks.

constexpr int kHandSide = 16;  // the last map is 2 x 2 (q = 2), so flatten order matters
constexpr int kQ = kHandSide / 8;
constexpr int kWidth = 8;  // channels of every convolution and of the dense layer

// Convolution k's output channel o is its input channel o % inputs at tap (ty, tx); biases 0.
// The dense layer and the head are all zeros, for the test to fill in.
CropCnnLayers passThroughLayers(float shift, int first_ty, int first_tx) {
  CropCnnLayers l;
  l.side = kHandSide;
  l.input_shift = shift;
  int inputs = 3;
  for (std::size_t k = 0; k < 3; ++k) {
    CropCnnLayers::Conv& c = l.conv[k];
    c.inputs = inputs;
    c.outputs = kWidth;
    c.weights.assign(static_cast<std::size_t>(kWidth) * inputs * 9, 0.0f);
    c.bias.assign(kWidth, 0.0f);
    const int tap = k == 0 ? first_ty * 3 + first_tx : 4;  // [o][i][ty][tx]
    for (int o = 0; o < kWidth; ++o) {
      c.weights[(static_cast<std::size_t>(o) * inputs + o % inputs) * 9 + tap] = 1.0f;
    }
    inputs = kWidth;
  }
  l.hidden.inputs = kWidth * kQ * kQ;
  l.hidden.outputs = kWidth;
  l.hidden.weights.assign(static_cast<std::size_t>(kWidth) * l.hidden.inputs, 0.0f);
  l.hidden.bias.assign(kWidth, 0.0f);
  l.head.inputs = kWidth;
  l.head.outputs = 3;
  l.head.weights.assign(3 * kWidth, 0.0f);
  l.head.bias.assign(3, 0.0f);
  return l;
}

std::uint8_t& at(Crop& c, int y, int x, int channel) {
  return c[(static_cast<std::size_t>(y) * kHandSide + x) * 3 + channel];
}

// max(0, max over block p (row-major in the 2 x 2 grid) of byte / 255 + shift) of one channel
// (0 = B, the first byte of a pixel): the last map's value for channel `channel`, worked out
// straight from the pixels.
float blockMax(const Crop& c, int p, int channel, float shift) {
  const int by = p / kQ, bx = p % kQ;
  int m = 0;
  for (int y = 8 * by; y < 8 * by + 8; ++y) {
    for (int x = 8 * bx; x < 8 * bx + 8; ++x) {
      m = std::max<int>(m, c[(static_cast<std::size_t>(y) * kHandSide + x) * 3 + channel]);
    }
  }
  return std::max(0.0f, static_cast<float>(m) / 255.0f + shift);
}

std::array<float, 3> runHand(const CropCnnLayers& l, CropCnnKernel kernel, const Crop& crop) {
  CropCnn cnn(l, kernel);
  std::array<float, 3> out{};
  cnn.forward(crop.data(), 1, out.data());
  return out;
}

TEST(CropCnnByHand, CentreTapPassThroughGivesBlockMaxima) {
  const float shift = -0.25f;
  CropCnnLayers l = passThroughLayers(shift, 1, 1);
  // Dense output h sums channel h over the four blocks; head output j sums dense outputs
  // h = j, j + 3, j + 6 with weight h + 1, plus bias j / 4.
  for (int h = 0; h < kWidth; ++h) {
    for (int p = 0; p < kQ * kQ; ++p) {
      l.hidden.weights[static_cast<std::size_t>(h) * l.hidden.inputs + h * kQ * kQ + p] = 1.0f;
    }
  }
  for (int j = 0; j < 3; ++j) {
    for (int h = j; h < kWidth; h += 3) l.head.weights[j * kWidth + h] = h + 1.0f;
    l.head.bias[j] = 0.25f * j;
  }
  // Random bytes below a limit that depends on the block and channel; with the shift, blocks
  // whose limit is 50 are cut by the ReLU to 0.
  std::mt19937 rng(41);
  Crop crop(static_cast<std::size_t>(kHandSide) * kHandSide * 3);
  const std::array<int, 4> limits = {50, 120, 200, 255};
  for (int y = 0; y < kHandSide; ++y) {
    for (int x = 0; x < kHandSide; ++x) {
      for (int ch = 0; ch < 3; ++ch) {
        const int p = (y / 8) * kQ + x / 8;
        at(crop, y, x, ch) = static_cast<std::uint8_t>(
            std::uniform_int_distribution<int>(0, limits[(p + ch) % 4])(rng));
      }
    }
  }
  std::array<float, 3> want{};
  for (int j = 0; j < 3; ++j) {
    want[j] = 0.25f * j;
    for (int h = j; h < kWidth; h += 3) {
      float sum = 0.0f;
      for (int p = 0; p < kQ * kQ; ++p) sum += blockMax(crop, p, h % 3, shift);
      want[j] += (h + 1.0f) * sum;
    }
  }
  for (CropCnnKernel kernel : availableKernels()) {
    SCOPED_TRACE(kernelName(kernel));
    const std::array<float, 3> got = runHand(l, kernel, crop);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got[j], want[j], 1e-5f) << "output " << j;
  }
  // A flat crop at byte 51: every block value is 51 / 255 - 1 / 4 = 0.2 - 0.25 < 0, so 0.
  for (CropCnnKernel kernel : availableKernels()) {
    const std::array<float, 3> got = runHand(l, kernel, flatCrop(kHandSide, 51, 51, 51));
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got[j], 0.25f * j, 1e-6f) << "output " << j;
  }
}

TEST(CropCnnByHand, FlattenIsChannelMajor) {
  CropCnnLayers l = passThroughLayers(0.0f, 1, 1);
  // Dense output o reads the single flattened value c * q * q + p (ONNX's channel-major
  // order) for these (c, p); head output j sums dense outputs h = j, j + 3, j + 6 with
  // weight h + 1.
  const std::array<std::pair<int, int>, kWidth> picks = {
      {{0, 3}, {1, 2}, {2, 1}, {3, 0}, {4, 3}, {5, 1}, {6, 2}, {7, 0}}};
  for (int o = 0; o < kWidth; ++o) {
    const auto [c, p] = picks[o];
    l.hidden.weights[static_cast<std::size_t>(o) * l.hidden.inputs + c * kQ * kQ + p] = 1.0f;
  }
  for (int j = 0; j < 3; ++j) {
    for (int h = j; h < kWidth; h += 3) l.head.weights[j * kWidth + h] = h + 1.0f;
  }
  // Background bytes below 100; in each block, one pixel per channel brighter than all of them,
  // and different for each block and channel.
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> dim(0, 99);
  std::uniform_int_distribution<int> in_block(0, 7);
  Crop crop(static_cast<std::size_t>(kHandSide) * kHandSide * 3);
  for (std::uint8_t& v : crop) v = static_cast<std::uint8_t>(dim(rng));
  for (int p = 0; p < kQ * kQ; ++p) {
    for (int ch = 0; ch < 3; ++ch) {
      at(crop, (p / kQ) * 8 + in_block(rng), (p % kQ) * 8 + in_block(rng), ch) =
          static_cast<std::uint8_t>(100 + 12 * (p * 3 + ch));
    }
  }
  // What the head gives when flattened index k is read as channel channelOf(k), block
  // blockOf(k).
  const auto headFor = [&](const std::function<int(int)>& channelOf,
                           const std::function<int(int)>& blockOf) {
    std::array<float, 3> out{};
    for (int j = 0; j < 3; ++j) {
      for (int h = j; h < kWidth; h += 3) {
        const int k = picks[h].first * kQ * kQ + picks[h].second;
        out[j] += (h + 1.0f) * blockMax(crop, blockOf(k), channelOf(k) % 3, 0.0f);
      }
    }
    return out;
  };
  const int kq2 = kQ * kQ;
  const std::array<float, 3> want =
      headFor([&](int k) { return k / kq2; }, [&](int k) { return k % kq2; });
  // The test can tell: read channel-last (k = p * channels + c), or with the blocks' rows and
  // columns swapped, the outputs would differ.
  const std::array<float, 3> channel_last =
      headFor([](int k) { return k % kWidth; }, [](int k) { return k / kWidth; });
  const std::array<float, 3> transposed = headFor(
      [&](int k) { return k / kq2; }, [&](int k) { return (k % kq2 % kQ) * kQ + k % kq2 / kQ; });
  for (const std::array<float, 3>& wrong : {channel_last, transposed}) {
    float diff = 0.0f;
    for (int j = 0; j < 3; ++j) diff = std::max(diff, std::abs(wrong[j] - want[j]));
    ASSERT_GT(diff, 0.1f);
  }
  for (CropCnnKernel kernel : availableKernels()) {
    SCOPED_TRACE(kernelName(kernel));
    const std::array<float, 3> got = runHand(l, kernel, crop);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got[j], want[j], 1e-5f) << "output " << j;
  }
}

TEST(CropCnnByHand, ConvTapsAreRowThenColumn) {
  // The first convolution reads its input at tap (ty, tx) = (0, 2): output (y, x) is input
  // (y - 1, x + 1). One white pixel at (7, 8), in block 1 (top right), lands at (8, 7) in
  // block 2 (bottom left). With the tap's row and column swapped it would land at (6, 9),
  // still in block 1.
  CropCnnLayers l = passThroughLayers(0.0f, 0, 2);
  // Dense output p (p < 4) sums block p over all channels; head output 0 sums them with
  // weight p + 1, output 1 with weight 1, output 2 is its bias 0.5.
  for (int p = 0; p < kQ * kQ; ++p) {
    for (int c = 0; c < kWidth; ++c) {
      l.hidden.weights[static_cast<std::size_t>(p) * l.hidden.inputs + c * kQ * kQ + p] = 1.0f;
    }
    l.head.weights[p] = p + 1.0f;
    l.head.weights[kWidth + p] = 1.0f;
  }
  l.head.bias[2] = 0.5f;
  Crop crop = flatCrop(kHandSide, 0, 0, 0);
  for (int ch = 0; ch < 3; ++ch) at(crop, 7, 8, ch) = 255;
  // Block 2 holds 1.0 on all 8 channels, the other blocks 0.
  const std::array<float, 3> want = {3.0f * kWidth, 1.0f * kWidth, 0.5f};
  for (CropCnnKernel kernel : availableKernels()) {
    SCOPED_TRACE(kernelName(kernel));
    const std::array<float, 3> got = runHand(l, kernel, crop);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got[j], want[j], 1e-5f) << "output " << j;
  }
  // At the border the tap reads the zero padding: a white pixel in row 15 moves to row 16,
  // outside the crop, and one in column 0 moves to column -1; nothing is left.
  Crop edge = flatCrop(kHandSide, 0, 0, 0);
  for (int ch = 0; ch < 3; ++ch) {
    at(edge, 15, 5, ch) = 255;
    at(edge, 3, 0, ch) = 255;
  }
  for (CropCnnKernel kernel : availableKernels()) {
    SCOPED_TRACE(kernelName(kernel));
    const std::array<float, 3> got = runHand(l, kernel, edge);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(got[j], j == 2 ? 0.5f : 0.0f, 1e-6f);
  }
}

// ---------------------------------------------------------------------------------------------
// A network with anti-aliased pooling, as tools/train_learned_detector.py --blur-pool writes it.

TEST(ReadCropCnnLayers, AntiAliasedNetworkIsReadWithItsLowPass) {
  std::string why = "not cleared";
  const std::optional<CropCnnLayers> l =
      readCropCnnLayers(kAntiAliasedModel.path, kAntiAliasedModel.side, &why);
  ASSERT_TRUE(l.has_value()) << why;
  EXPECT_EQ(why, "");
  EXPECT_TRUE(l->blur_pool);
  for (const CropCnnLayers::Conv& c : l->conv) EXPECT_EQ(c.outputs, 8);
  EXPECT_EQ(l->hidden.inputs, 8 * 3 * 3);
  // The shipped networks pool plainly.
  for (const Model& m : kShippedModels) EXPECT_FALSE(layersOf(m).blur_pool) << m.name;
}

TEST(CropCnnOnAntiAliasedModel, MatchesOpenCvDnnWithEachKernel) {
  std::vector<Crop> crops = testCrops(kAntiAliasedModel.side, 41);
  const std::vector<float> want = runOpenCv(kAntiAliasedModel, crops);
  for (CropCnnKernel kernel : availableKernels()) {
    SCOPED_TRACE(kernelName(kernel));
    CropCnn cnn(layersOf(kAntiAliasedModel), kernel);
    expectAllNear(runCropCnn(cnn, crops), want, 1e-5f, 1e-4f);
  }
}

TEST(ReadCropCnnLayers, LowPassWithOtherWeightsIsNotThisNetwork) {
  // The file with the centre tap of one low-pass kernel changed from 4 / 16 to 5 / 16: OpenCV
  // reads it, but the reader does not take it for the anti-aliased pooling.
  std::ifstream in(kAntiAliasedModel.path, std::ios::binary);
  std::string model((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::array<float, 9> binomial = {1, 2, 1, 2, 4, 2, 1, 2, 1};
  std::string kernel(9 * sizeof(float), '\0');
  for (std::size_t i = 0; i < 9; ++i) {
    const float v = binomial[i] / 16.0f;
    std::memcpy(&kernel[i * sizeof(float)], &v, sizeof v);
  }
  const std::size_t at = model.find(kernel);
  ASSERT_NE(at, std::string::npos) << "no binomial kernel in " << kAntiAliasedModel.path;
  const float changed = 5.0f / 16.0f;
  std::memcpy(&model[at + 4 * sizeof(float)], &changed, sizeof changed);
  const std::string path = ::testing::TempDir() + "/crop_cnn_test_other_low_pass.onnx";
  std::ofstream(path, std::ios::binary) << model;
  EXPECT_NO_THROW(cv::dnn::readNetFromONNX(path));
  std::string why;
  EXPECT_FALSE(readCropCnnLayers(path, 24, &why).has_value());
  EXPECT_THAT(why, HasSubstr("not followed by the binomial 3x3 low-pass of stride 2 over each of "
                             "its 8 channels (other weights)"));
}

// ---------------------------------------------------------------------------------------------
// Random layers against a plain implementation of the network, written out straight from its
// definition (planes of floats, channel-major), for both kinds of pooling.

// One channel-major map: [channel][y][x].
struct Planes {
  int channels = 0, size = 0;
  std::vector<float> v;
  float& at(int c, int y, int x) { return v[(static_cast<std::size_t>(c) * size + y) * size + x]; }
  float get(int c, int y, int x) const {
    if (y < 0 || x < 0 || y >= size || x >= size) return 0.0f;  // zero padding
    return v[(static_cast<std::size_t>(c) * size + y) * size + x];
  }
};

Planes plainConvRelu(const Planes& in, const CropCnnLayers::Conv& c) {
  Planes out{c.outputs, in.size,
             std::vector<float>(static_cast<std::size_t>(c.outputs) * in.size * in.size)};
  for (int o = 0; o < c.outputs; ++o) {
    for (int y = 0; y < in.size; ++y) {
      for (int x = 0; x < in.size; ++x) {
        double sum = c.bias[static_cast<std::size_t>(o)];
        for (int i = 0; i < c.inputs; ++i) {
          for (int ty = 0; ty < 3; ++ty) {
            for (int tx = 0; tx < 3; ++tx) {
              sum += c.weights[((static_cast<std::size_t>(o) * c.inputs + i) * 3 + ty) * 3 + tx] *
                     in.get(i, y + ty - 1, x + tx - 1);
            }
          }
        }
        out.at(o, y, x) = std::max(0.0f, static_cast<float>(sum));
      }
    }
  }
  return out;
}

// A 2x2 max-pool of stride 2; or of stride 1 followed by [1 2 1] x [1 2 1] / 16 at stride 2
// with a zero border.
Planes plainPool(const Planes& in, bool blur) {
  const int half = in.size / 2;
  Planes out{in.channels, half,
             std::vector<float>(static_cast<std::size_t>(in.channels) * half * half)};
  for (int c = 0; c < in.channels; ++c) {
    const auto max4 = [&](int y, int x) {
      return std::max(std::max(in.get(c, y, x), in.get(c, y, x + 1)),
                      std::max(in.get(c, y + 1, x), in.get(c, y + 1, x + 1)));
    };
    for (int y = 0; y < half; ++y) {
      for (int x = 0; x < half; ++x) {
        if (!blur) {
          out.at(c, y, x) = max4(2 * y, 2 * x);
          continue;
        }
        const int m = in.size - 1;  // the stride-1 max-pool's map is m x m
        double sum = 0.0;
        for (int a = -1; a <= 1; ++a) {
          for (int b = -1; b <= 1; ++b) {
            const int my = 2 * y + a, mx = 2 * x + b;
            if (my < 0 || mx < 0 || my >= m || mx >= m) continue;
            sum += (a == 0 ? 2.0 : 1.0) * (b == 0 ? 2.0 : 1.0) / 16.0 * max4(my, mx);
          }
        }
        out.at(c, y, x) = static_cast<float>(sum);
      }
    }
  }
  return out;
}

std::array<float, 3> plainForward(const CropCnnLayers& l, const Crop& crop) {
  const int s = l.side;
  Planes p{3, s, std::vector<float>(static_cast<std::size_t>(3) * s * s)};
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < s; ++y) {
      for (int x = 0; x < s; ++x) {
        p.at(c, y, x) =
            crop[(static_cast<std::size_t>(y) * s + x) * 3 + c] / 255.0f + l.input_shift;
      }
    }
  }
  for (const CropCnnLayers::Conv& c : l.conv) p = plainPool(plainConvRelu(p, c), l.blur_pool);
  std::vector<float> hidden(static_cast<std::size_t>(l.hidden.outputs));
  for (int o = 0; o < l.hidden.outputs; ++o) {
    double sum = l.hidden.bias[static_cast<std::size_t>(o)];
    for (int i = 0; i < l.hidden.inputs; ++i) {
      sum += l.hidden.weights[static_cast<std::size_t>(o) * l.hidden.inputs + i] *
             p.v[static_cast<std::size_t>(i)];  // channel-major flatten, as ONNX
    }
    hidden[static_cast<std::size_t>(o)] = std::max(0.0f, static_cast<float>(sum));
  }
  std::array<float, 3> out{};
  for (int j = 0; j < 3; ++j) {
    double sum = l.head.bias[static_cast<std::size_t>(j)];
    for (int h = 0; h < l.head.inputs; ++h) {
      sum += l.head.weights[static_cast<std::size_t>(j) * l.head.inputs + h] *
             hidden[static_cast<std::size_t>(h)];
    }
    out[static_cast<std::size_t>(j)] = static_cast<float>(sum);
  }
  return out;
}

// Layers of the trained shapes (16, 32, 48 channels, 64 hidden) with weights drawn at random at
// about the scale that keeps activations near 1.
CropCnnLayers randomLayers(int side, bool blur, unsigned seed) {
  std::mt19937 rng(seed);
  const auto fill = [&](std::vector<float>& v, std::size_t n, double fan_in) {
    std::normal_distribution<float> d(0.0f, static_cast<float>(std::sqrt(2.0 / fan_in)));
    v.resize(n);
    for (float& x : v) x = d(rng);
  };
  CropCnnLayers l;
  l.side = side;
  l.input_shift = -0.5f;
  l.blur_pool = blur;
  const std::array<int, 4> widths = {3, 16, 32, 48};
  for (std::size_t k = 0; k < 3; ++k) {
    CropCnnLayers::Conv& c = l.conv[k];
    c.inputs = widths[k];
    c.outputs = widths[k + 1];
    fill(c.weights, static_cast<std::size_t>(c.outputs) * c.inputs * 9, 9.0 * c.inputs);
    fill(c.bias, static_cast<std::size_t>(c.outputs), 100.0);
  }
  l.hidden.inputs = 48 * (side / 8) * (side / 8);
  l.hidden.outputs = 64;
  fill(l.hidden.weights, static_cast<std::size_t>(64) * l.hidden.inputs, l.hidden.inputs);
  fill(l.hidden.bias, 64, 100.0);
  l.head.inputs = 64;
  l.head.outputs = 3;
  fill(l.head.weights, 3 * 64, 64.0);
  fill(l.head.bias, 3, 100.0);
  return l;
}

TEST(CropCnnPlain, BothPoolingsMatchAPlainImplementationOnRandomLayers) {
  for (const bool blur : {false, true}) {
    for (const int side : {24, 32}) {
      SCOPED_TRACE(std::string(blur ? "anti-aliased" : "max") + " pooling, side " +
                   std::to_string(side));
      const CropCnnLayers l = randomLayers(side, blur, 7u + static_cast<unsigned>(side));
      const std::vector<Crop> crops = testCrops(side, 31);
      std::vector<float> want;
      for (const Crop& c : crops) {
        const std::array<float, 3> o = plainForward(l, c);
        want.insert(want.end(), o.begin(), o.end());
      }
      for (CropCnnKernel kernel : availableKernels()) {
        SCOPED_TRACE(kernelName(kernel));
        CropCnn cnn(l, kernel);
        expectAllNear(runCropCnn(cnn, crops), want, 1e-4f, 1e-4f);
      }
    }
  }
}

TEST(CropCnnPlain, TheTwoPoolingsGiveDifferentOutputs) {
  // The same weights with the other pooling: the test above would pass for a pass that ignored
  // blur_pool only if the two kinds agreed, which they must not.
  CropCnnLayers blur = randomLayers(24, true, 5u);
  CropCnnLayers plain = blur;
  plain.blur_pool = false;
  const std::vector<Crop> crops = testCrops(24, 32);
  CropCnn a(blur), b(plain);
  const std::vector<float> oa = runCropCnn(a, crops), ob = runCropCnn(b, crops);
  int differ = 0;
  for (std::size_t i = 0; i < oa.size(); ++i) differ += std::abs(oa[i] - ob[i]) > 1e-3f;
  EXPECT_GT(differ, static_cast<int>(oa.size()) / 2);
}

}  // namespace
}  // namespace laserbt::perception
