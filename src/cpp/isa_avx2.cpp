// four lanes (compiled with -mavx2; chosen at run time only where the CPU has AVX2)
#define SCARAPID_REAL lanes::V<4>
#define SCARAPID_ISA isa_avx2
#define SCARAPID_ISA_NAME "avx2"
#include "isa_impl.hpp"
