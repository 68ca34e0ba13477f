// double: one point at a time (the serial path, and the reference every SIMD lane equals)
#define SCARAPID_REAL double
#define SCARAPID_ISA isa_scalar
#define SCARAPID_ISA_NAME "scalar"
#include "isa_impl.hpp"
