// The layer kernels of CropCnn (crop_cnn_kernels.h says why this file is compiled twice and
// includes nothing from the standard library).
#include "perception/crop_cnn_kernels.h"

#ifndef LASERBT_CROP_CNN_NAMESPACE
#define LASERBT_CROP_CNN_NAMESPACE portable
#endif

namespace laserbt::perception::crop_cnn_kernels::LASERBT_CROP_CNN_NAMESPACE {
namespace {

// Eight floats: one AVX register; without AVX a pair of SSE registers (a 32-byte vector type
// would be split into scalar code there).
#if defined(__AVX__)
typedef float v8 __attribute__((vector_size(32)));

[[gnu::always_inline]] inline v8 load(const float* p) {
  v8 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(float* p, v8 v) { __builtin_memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline v8 vmax(v8 a, v8 b) { return a > b ? a : b; }
#else
typedef float v4 __attribute__((vector_size(16)));
struct v8 {
  v4 lo, hi;
};

[[gnu::always_inline]] inline v8 load(const float* p) {
  v8 v;
  __builtin_memcpy(&v.lo, p, sizeof v.lo);
  __builtin_memcpy(&v.hi, p + 4, sizeof v.hi);
  return v;
}
[[gnu::always_inline]] inline void store(float* p, v8 v) {
  __builtin_memcpy(p, &v.lo, sizeof v.lo);
  __builtin_memcpy(p + 4, &v.hi, sizeof v.hi);
}
[[gnu::always_inline]] inline v8 vmax(v8 a, v8 b) {
  return {a.lo > b.lo ? a.lo : b.lo, a.hi > b.hi ? a.hi : b.hi};
}
[[gnu::always_inline]] inline v8 operator*(v8 a, float s) { return {a.lo * s, a.hi * s}; }
[[gnu::always_inline]] inline v8& operator+=(v8& a, v8 b) {
  a.lo += b.lo;
  a.hi += b.hi;
  return a;
}
#endif

// P neighbouring output pixels of one row times NB blocks of 8 output channels: each weight
// vector loaded serves P pixels, each input value NB blocks. `in` points at the top-left input
// of the first pixel's 3x3 window, `w` at the first block's [3][3][cin][8] weights, `dst` at the
// first pixel's first channel of the block in the row buffer.
template <int P, int NB>
[[gnu::always_inline]] inline void convBlock(const float* in, int row_stride, int cin,
                                             const float* w, const float* bias, float* dst,
                                             int cout) {
  const int block_stride = 9 * cin * 8;
  v8 acc[P][NB];
#pragma GCC unroll 8
  for (int b = 0; b < NB; ++b) {
    const v8 bv = load(bias + 8 * b);
#pragma GCC unroll 8
    for (int p = 0; p < P; ++p) acc[p][b] = bv;
  }
  for (int dy = 0; dy < 3; ++dy) {
    for (int dx = 0; dx < 3; ++dx) {
      const float* ip = in + dy * row_stride + dx * cin;
      const float* wp = w + (dy * 3 + dx) * cin * 8;
      for (int c = 0; c < cin; ++c) {
        v8 wv[NB];
#pragma GCC unroll 8
        for (int b = 0; b < NB; ++b) wv[b] = load(wp + b * block_stride + c * 8);
#pragma GCC unroll 8
        for (int p = 0; p < P; ++p) {
          const float s = ip[p * cin + c];
#pragma GCC unroll 8
          for (int b = 0; b < NB; ++b) acc[p][b] += wv[b] * s;
        }
      }
    }
  }
  const v8 zero = {};
#pragma GCC unroll 8
  for (int p = 0; p < P; ++p) {
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) store(dst + p * cout + 8 * b, vmax(acc[p][b], zero));
  }
}

// One output row (ReLU applied) for NB blocks starting at block `first`.
template <int NB>
void convRow(const float* in, int w, int cin, const float* weights, const float* bias, int cout,
             int first, float* row) {
  const int row_stride = (w + 2) * cin;
  const float* wb = weights + first * 9 * cin * 8;
  const float* bb = bias + first * 8;
  float* dst = row + first * 8;
  int x = 0;
  for (; x + 6 <= w; x += 6) {
    convBlock<6, NB>(in + x * cin, row_stride, cin, wb, bb, dst + x * cout, cout);
  }
  for (; x + 2 <= w; x += 2) {
    convBlock<2, NB>(in + x * cin, row_stride, cin, wb, bb, dst + x * cout, cout);
  }
  for (; x < w; ++x) convBlock<1, NB>(in + x * cin, row_stride, cin, wb, bb, dst + x * cout, cout);
}

// One output row (ReLU applied) of all cout channels, two blocks of 8 at a time.
void convRowAllBlocks(const float* in, int w, int cin, const float* weights, const float* bias,
                      int cout, float* row) {
  const int blocks = cout / 8;
  int b = 0;
  for (; b + 2 <= blocks; b += 2) convRow<2>(in, w, cin, weights, bias, cout, b, row);
  for (; b < blocks; ++b) convRow<1>(in, w, cin, weights, bias, cout, b, row);
}

// Up to 8 blocks of outputs at once (independent accumulators keep the FMA units busy).
template <int NB>
void denseBlocks(const float* in, int nin, const float* weights, const float* bias, int nout,
                 bool relu, int first, float* out) {
  v8 acc[NB];
#pragma GCC unroll 8
  for (int b = 0; b < NB; ++b) acc[b] = load(bias + (first + b) * 8);
  for (int i = 0; i < nin; ++i) {
    const float s = in[i];
    const float* wi = weights + i * nout + first * 8;
#pragma GCC unroll 8
    for (int b = 0; b < NB; ++b) acc[b] += load(wi + 8 * b) * s;
  }
  const v8 zero = {};
#pragma GCC unroll 8
  for (int b = 0; b < NB; ++b) store(out + (first + b) * 8, relu ? vmax(acc[b], zero) : acc[b]);
}

}  // namespace

void convReluPool(const float* in, int h, int w, int cin, const float* weights, const float* bias,
                  int cout, float* rows, float* out, int pad) {
  const int ow = w / 2;
  const int out_stride = (ow + 2 * pad) * cout;
  for (int y = 0; y < h; ++y) {
    float* row = rows + (y & 1) * w * cout;
    convRowAllBlocks(in + y * (w + 2) * cin, w, cin, weights, bias, cout, row);
    if ((y & 1) == 0) continue;
    const float* r0 = rows;
    const float* r1 = rows + w * cout;
    float* o = out + (y / 2 + pad) * out_stride + pad * cout;
    for (int x = 0; x < ow; ++x) {
      for (int c = 0; c < cout; c += 8) {
        const int a = 2 * x * cout + c;
        const v8 m =
            vmax(vmax(load(r0 + a), load(r0 + a + cout)), vmax(load(r1 + a), load(r1 + a + cout)));
        store(o + x * cout + c, m);
      }
    }
  }
}

void convReluBlurPool(const float* in, int h, int w, int cin, const float* weights,
                      const float* bias, int cout, float* scratch, float* out, int pad) {
  const int oh = h / 2, ow = w / 2;
  const int row = w * cout;
  // The whole conv - ReLU map, h rows of w pixels.
  float* map = scratch;
  for (int y = 0; y < h; ++y) {
    convRowAllBlocks(in + y * (w + 2) * cin, w, cin, weights, bias, cout, map + y * row);
  }
  // The 2x2 max-pool at stride 1 gives an (h - 1) x (w - 1) map m; the binomial low-pass at
  // stride 2 with a zero border gives out[i][j] = sum k[a] k[b] m[2i + a][2j + b] / 16 over
  // a, b in -1..1, k = (1, 2, 1). First along the rows: across[y][j] for y in 0..h - 2.
  float* across = scratch + h * row;
  const v8 zero = {};
  for (int y = 0; y + 1 < h; ++y) {
    const float* r0 = map + y * row;
    const float* r1 = r0 + row;
    float* a = across + y * ow * cout;
    for (int j = 0; j < ow; ++j) {
      for (int c = 0; c < cout; c += 8) {
        v8 sum = zero;
        for (int t = -1; t <= 1; ++t) {
          const int x = 2 * j + t;
          if (x < 0 || x + 1 >= w) continue;  // outside m: the low-pass's zero border
          const int i = x * cout + c;
          const v8 m = vmax(vmax(load(r0 + i), load(r0 + i + cout)),
                            vmax(load(r1 + i), load(r1 + i + cout)));
          sum += t == 0 ? m * 2.0f : m;
        }
        store(a + j * cout + c, sum);
      }
    }
  }
  // Then down the columns, into the padded output.
  const int out_stride = (ow + 2 * pad) * cout;
  for (int i = 0; i < oh; ++i) {
    float* o = out + (i + pad) * out_stride + pad * cout;
    for (int j = 0; j < ow * cout; j += 8) {
      v8 sum = zero;
      for (int t = -1; t <= 1; ++t) {
        const int y = 2 * i + t;
        if (y < 0 || y + 1 >= h) continue;
        const v8 v = load(across + y * ow * cout + j);
        sum += t == 0 ? v * 2.0f : v;
      }
      store(o + j, sum * (1.0f / 16.0f));
    }
  }
}

void dense(const float* in, int nin, const float* weights, const float* bias, int nout, bool relu,
           float* out) {
  const int blocks = nout / 8;
  int b = 0;
  for (; b + 8 <= blocks; b += 8) denseBlocks<8>(in, nin, weights, bias, nout, relu, b, out);
  for (; b + 2 <= blocks; b += 2) denseBlocks<2>(in, nin, weights, bias, nout, relu, b, out);
  for (; b < blocks; ++b) denseBlocks<1>(in, nin, weights, bias, nout, relu, b, out);
}

}  // namespace laserbt::perception::crop_cnn_kernels::LASERBT_CROP_CNN_NAMESPACE
