#pragma once
// The layer kernels of CropCnn (perception/crop_cnn.h). crop_cnn_kernels.cpp is compiled twice:
// as namespace `portable` with the build's own flags, and as namespace `avx2` with AVX2 and FMA
// (crop_cnn_kernels_avx2.cpp). The caller picks one after checking the CPU. Plain pointers and
// sizes only: nothing from the standard library is instantiated in the AVX2 object, so the
// linker can never take AVX2 code for something the portable code also uses.
//
// convReluPool: conv 3x3 - ReLU - max-pool 2x2 (stride 2) of one crop.
//   in       (h + 2) x (w + 2) x cin floats, row-major, channels innermost, with a zero border
//            (the convolution's padding); h, w even
//   weights  [cout / 8][3][3][cin][8]; bias: cout floats; cout a multiple of 8
//   rows     scratch, 2 x w x cout floats
//   out      the pooled (h / 2) x (w / 2) x cout map, written at `pad` rows and columns into a
//            buffer of rows of (w / 2 + 2 pad) x cout floats (pad 1: the next layer's zero
//            border is left as it is)
// convReluBlurPool: conv 3x3 - ReLU - max-pool 2x2 (stride 1) - binomial low-pass 3x3
//   ([1 2 1] x [1 2 1] / 16, stride 2, zero padding 1) of one crop: the anti-aliased pooling of
//   tools/train_learned_detector.py --blur-pool. The same arguments as convReluPool, except
//   scratch: h x w x cout + (h - 1) x (w / 2) x cout floats.
// dense: out[o] = bias[o] + sum_i in[i] x weights[i][o] (weights [nin][nout]), then max(0, .)
//   when relu; nout a multiple of 8.

namespace laserbt::perception::crop_cnn_kernels {

namespace portable {
void convReluPool(const float* in, int h, int w, int cin, const float* weights, const float* bias,
                  int cout, float* rows, float* out, int pad);
void convReluBlurPool(const float* in, int h, int w, int cin, const float* weights,
                      const float* bias, int cout, float* scratch, float* out, int pad);
void dense(const float* in, int nin, const float* weights, const float* bias, int nout, bool relu,
           float* out);
}  // namespace portable

namespace avx2 {
void convReluPool(const float* in, int h, int w, int cin, const float* weights, const float* bias,
                  int cout, float* rows, float* out, int pad);
void convReluBlurPool(const float* in, int h, int w, int cin, const float* weights,
                      const float* bias, int cout, float* scratch, float* out, int pad);
void dense(const float* in, int nin, const float* weights, const float* bias, int nout, bool relu,
           float* out);
}  // namespace avx2

}  // namespace laserbt::perception::crop_cnn_kernels
