// eight lanes (compiled with -mavx512f; chosen at run time only where the CPU has AVX-512F)
#define SCARAPID_REAL lanes::V<8>
#define SCARAPID_ISA isa_avx512
#define SCARAPID_ISA_NAME "avx512"
#include "isa_impl.hpp"
