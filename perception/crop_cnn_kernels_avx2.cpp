// crop_cnn_kernels.cpp again, as namespace avx2: perception/CMakeLists.txt compiles this file
// with -mavx2 -mfma. CropCnn calls it only where the CPU has both (cropCnnAvx2Available()).
#define LASERBT_CROP_CNN_NAMESPACE avx2
#include "perception/crop_cnn_kernels.cpp"
