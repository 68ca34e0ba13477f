// two lanes (SSE2, every x86-64 CPU; NEON elsewhere)
#define SCARAPID_REAL lanes::V<2>
#define SCARAPID_ISA isa_sse2
#define SCARAPID_ISA_NAME "sse2"
#include "isa_impl.hpp"
