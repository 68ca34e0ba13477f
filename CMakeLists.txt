cmake_minimum_required(VERSION 3.20)
project(scarapid LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# Integrity: the sha256 of every generated/ file compiled here must equal the
# one MANIFEST.json records, or the build stops (a hand edit, a partial copy or
# a stale manifest). The digest and the computed hashes are compiled in, and
# import compares them with the shipped manifest as well.
file(GLOB_RECURSE SCARAPID_GENERATED LIST_DIRECTORIES false CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/generated/*")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SCARAPID_GENERATED})
file(READ "${CMAKE_SOURCE_DIR}/generated/MANIFEST.json" SCARAPID_MANIFEST)
string(JSON SCARAPID_DIGEST GET "${SCARAPID_MANIFEST}" digest)
string(JSON SCARAPID_N_OUTPUTS LENGTH "${SCARAPID_MANIFEST}" outputs)
set(SCARAPID_SOURCE_HASHES "")
set(SCARAPID_LISTED "")
math(EXPR _last "${SCARAPID_N_OUTPUTS} - 1")
foreach(i RANGE ${_last})
  string(JSON _name MEMBER "${SCARAPID_MANIFEST}" outputs ${i})
  string(JSON _want GET "${SCARAPID_MANIFEST}" outputs "${_name}")
  set(_path "${CMAKE_SOURCE_DIR}/generated/${_name}")
  if(NOT EXISTS "${_path}")
    message(FATAL_ERROR "generated/${_name} is listed in generated/MANIFEST.json but missing; run `make generate`")
  endif()
  file(SHA256 "${_path}" _got)
  if(NOT _got STREQUAL _want)
    message(FATAL_ERROR "generated/${_name} has sha256 ${_got}, but generated/MANIFEST.json records ${_want}: "
                        "the file was edited by hand or the manifest is stale; run `make generate`")
  endif()
  string(APPEND SCARAPID_SOURCE_HASHES "${_name}=${_got},")
  list(APPEND SCARAPID_LISTED "${_path}")
endforeach()
foreach(_path ${SCARAPID_GENERATED})
  file(RELATIVE_PATH _name "${CMAKE_SOURCE_DIR}/generated" "${_path}")
  if(NOT _name STREQUAL "MANIFEST.json" AND NOT _path IN_LIST SCARAPID_LISTED)
    message(FATAL_ERROR "generated/${_name} is not recorded in generated/MANIFEST.json; run `make generate`")
  endif()
endforeach()

# Sanitizer builds (.ci/sanitize.sh): e.g. "-fsanitize=address,undefined -fno-omit-frame-pointer".
set(SCARAPID_SANITIZER_FLAGS "" CACHE STRING "compile and link flags of a sanitizer build")
if(SCARAPID_SANITIZER_FLAGS)
  separate_arguments(_san_flags UNIX_COMMAND "${SCARAPID_SANITIZER_FLAGS}")
  add_compile_options(${_san_flags})
  add_link_options(${_san_flags})
endif()

# Every kernel is evaluated through its lane template (generated/<m>_lanes.hpp),
# instantiated once per instruction set in isa_*.cpp and chosen at run time by
# CPU. Contraction into FMA is off everywhere, so every table gives the same
# bits (SIMD lanes equal the scalar path) on every CPU.
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy; print(numpy.get_include())"
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE SCARAPID_NUMPY_INCLUDE)
file(GLOB SCARAPID_GENERATED_C CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/generated/*.c")
# The SIMD tables to build (scalar is always there); a sanitizer build takes a subset, since each
# table instantiates every kernel once more.
set(SCARAPID_ISAS "sse2;avx2;avx512" CACHE STRING "SIMD tables to compile (sse2, avx2, avx512)")
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64|i.86")
  list(REMOVE_ITEM SCARAPID_ISAS avx2 avx512)
endif()
set(SCARAPID_ISA_SOURCES src/cpp/isa_scalar.cpp)
set(SCARAPID_ISA_DEFS "")
foreach(_isa ${SCARAPID_ISAS})
  list(APPEND SCARAPID_ISA_SOURCES src/cpp/isa_${_isa}.cpp)
  string(TOUPPER "${_isa}" _up)
  list(APPEND SCARAPID_ISA_DEFS SCARAPID_HAVE_${_up})
endforeach()
set_source_files_properties(src/cpp/isa_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(src/cpp/isa_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f")
# Extra flags of the lane tables alone (a sanitizer build lightens their instrumentation: each is a
# few functions of tens of thousands of statements, where most of an instrumented build's time goes)
set(SCARAPID_LANE_FLAGS "" CACHE STRING "extra compile flags of the SIMD tables (isa_*.cpp)")
if(SCARAPID_LANE_FLAGS)
  separate_arguments(_lane_flags UNIX_COMMAND "${SCARAPID_LANE_FLAGS}")
  set_property(SOURCE ${SCARAPID_ISA_SOURCES} APPEND PROPERTY COMPILE_OPTIONS ${_lane_flags})
endif()
add_library(scarapid_kernels STATIC ${SCARAPID_GENERATED_C} src/cpp/kernel.cpp src/cpp/core.cpp
            src/cpp/zgrid.cpp ${SCARAPID_ISA_SOURCES})
target_compile_definitions(scarapid_kernels PRIVATE ${SCARAPID_ISA_DEFS})
target_include_directories(scarapid_kernels PUBLIC src/cpp generated)
# (no loop-to-memcpy: the lane copies are a few doubles, a libc call per group costs more)
target_compile_options(scarapid_kernels PRIVATE
                       $<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off -fno-math-errno -fno-tree-loop-distribute-patterns>)
set_target_properties(scarapid_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
find_package(Threads REQUIRED)
target_link_libraries(scarapid_kernels PUBLIC Threads::Threads)

nanobind_add_module(_core NB_STATIC src/cpp/bindings.cpp)
target_link_libraries(_core PRIVATE scarapid_kernels)
target_include_directories(_core PRIVATE "${SCARAPID_NUMPY_INCLUDE}")
target_compile_definitions(_core PRIVATE SCARAPID_MANIFEST_DIGEST="${SCARAPID_DIGEST}"
                           SCARAPID_SOURCE_HASHES="${SCARAPID_SOURCE_HASHES}")

install(TARGETS _core LIBRARY DESTINATION scarapid)
install(FILES generated/MANIFEST.json DESTINATION scarapid)

# The typed stub of the module (nanobind's stubgen), shipped beside it with
# py.typed. A sanitizer build cannot import the module without its runtime
# preloaded, so it ships none.
if(NOT SCARAPID_SANITIZER_FLAGS)
  nanobind_add_stub(_core_stub MODULE _core OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/_core.pyi"
                    PYTHON_PATH $<TARGET_FILE_DIR:_core> DEPENDS _core)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_core.pyi" DESTINATION scarapid)
endif()

# the engine's sources that a family built at run time is compiled from (scarapid._runtime)
install(FILES src/cpp/core.hpp src/cpp/engine.hpp src/cpp/lanes.hpp src/cpp/isa_impl.hpp src/cpp/module.cpp
              src/cpp/isa_scalar.cpp src/cpp/isa_sse2.cpp src/cpp/isa_avx2.cpp src/cpp/isa_avx512.cpp
        DESTINATION scarapid/_cpp)
# codegen/ ships as scarapid._codegen (its imports are relative): a family the wheel does not hold is
# derived by it (with CasADi, the codegen extra) at first use. (wheel.packages cannot rename a package.)
install(DIRECTORY codegen/ DESTINATION scarapid/_codegen FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
# instruction tapes for the interval enclosures (scarapid.ngamsom.intervals)
install(FILES generated/ngamsom_tapes.json DESTINATION scarapid)
# the controller kernels that `scarapid export` copies into a standalone C package
install(DIRECTORY generated/export/ DESTINATION scarapid/export/kernels)
