cmake_minimum_required(VERSION 3.20)
project(scarapid LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# The manifest digest is compiled into the module; import compares it with the
# shipped manifest, so a build from another generated/ refuses to load.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/generated/MANIFEST.json")
file(READ "${CMAKE_SOURCE_DIR}/generated/MANIFEST.json" SCARAPID_MANIFEST)
string(JSON SCARAPID_DIGEST GET "${SCARAPID_MANIFEST}" digest)

# Sanitizer builds (.ci/sanitize.sh): e.g. "-fsanitize=address,undefined -fno-omit-frame-pointer".
set(SCARAPID_SANITIZER_FLAGS "" CACHE STRING "compile and link flags of a sanitizer build")
if(SCARAPID_SANITIZER_FLAGS)
  separate_arguments(_san_flags UNIX_COMMAND "${SCARAPID_SANITIZER_FLAGS}")
  add_compile_options(${_san_flags})
  add_link_options(${_san_flags})
endif()

# generated/ (CasADi output) and src/cpp (hand-written loops) form one static library.
file(GLOB SCARAPID_GENERATED_C CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/generated/*.c")
add_library(scarapid_kernels STATIC ${SCARAPID_GENERATED_C} src/cpp/kernel.cpp src/cpp/integrators.cpp
            src/cpp/zgrid.cpp)
target_include_directories(scarapid_kernels PUBLIC src/cpp generated)
set_target_properties(scarapid_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
find_package(Threads REQUIRED)
target_link_libraries(scarapid_kernels PUBLIC Threads::Threads)

nanobind_add_module(_core NB_STATIC src/cpp/bindings.cpp)
target_link_libraries(_core PRIVATE scarapid_kernels)
target_compile_definitions(_core PRIVATE SCARAPID_MANIFEST_DIGEST="${SCARAPID_DIGEST}")

install(TARGETS _core LIBRARY DESTINATION scarapid)
install(FILES generated/MANIFEST.json DESTINATION scarapid)
# instruction tapes for the interval enclosures (scarapid.ngamsom.intervals)
install(FILES generated/ngamsom_tapes.json DESTINATION scarapid)
# the controller kernels that `scarapid export` copies into a standalone C package
install(DIRECTORY generated/export/ DESTINATION scarapid/export/kernels)
