# TwisterForge: OpenMP target offload of the particle kernels (theory.md §8.1: >= 1e9
# particle-steps/s on an H100; Kernels/Particles/ParticleKernels.h).
#
#   TWISTERFORGE_OFFLOAD         AUTO (default) | ON | OFF
#     AUTO  offload when a small C++ program with an `omp target` region that calls libm
#           compiles AND links with the offload flags below; the host loops otherwise
#     ON    the same check; the configure fails when it does not pass
#     OFF   no offload: the host loops only
#   TWISTERFORGE_OFFLOAD_TARGET  GCC's offload target, -foffload=<target> (default nvptx-none)
#
# Flags (GCC; gcc-12-offload-nvptx provides the nvptx-none target):
#   compile  -fopenmp -foffload=<target>
#   link     -fopenmp -foffload=<target> -foffload-options=-lm
#            (-lm: the device libm for sqrt, sin, ... in the kernels)
#            and, with GNU ld, -Wl,-z,notext: GCC 12's crtoffloadtable.o has a relocation in
#            .rodata, which binutils >= 2.40 reports as "creating DT_TEXTREL in a PIE / shared
#            object"; -z notext says that this text relocation is expected.
#
# Defines, after include():
#   TWISTERFORGE_OFFLOAD_ENABLED  TRUE or FALSE
#   twisterforge_enable_offload(<target>)
#     adds to <target>:
#       - always (GNU, Clang): -ffp-contract=off, so that no FMA is contracted on the host or
#         the device and the particle results are the same bits on every ISA (a host-only build
#         and an offload build agree; Testing/Cxx/TestParticlesOffload.cpp checks it); and -fno-math-errno: sqrt
#         need not set errno, so loops with roots vectorize (sqrtps/sqrtpd: the same correctly
#         rounded roots, no result changes);
#       - with offload: the compile options (PRIVATE), the TWISTERFORGE_OFFLOAD definition
#         (PRIVATE) and the link options (PUBLIC: the final link of a program or shared library
#         that contains <target>'s objects is where mkoffload builds the device image);
#       - without offload, where the compiler accepts it: -foffload=disable, to compile
#         (PRIVATE) and to link (PUBLIC). A GCC configured with offload targets (Debian's, with
#         gcc-12-offload-nvptx installed) offloads by default: any translation unit that uses a
#         `declare target` function (FunnelFlow.h, CounterRandom.h, ...) carries
#         .gnu.offload_lto sections even with -foffload=disable at compile time, and a final
#         link that sees them without -fopenmp (CMake's OpenMP::OpenMP_CXX links libgomp, not
#         -fopenmp) fails with undefined __offload_func_table; -foffload=disable at the link
#         tells the driver to ignore them.
#
# One status line says which. The check's result is cached as TWISTERFORGE_OFFLOAD_WORKS_<target>;
# remove that entry (or the cache) to check again after installing an offload compiler.
include_guard(GLOBAL)
include(CheckCXXSourceCompiles)
include(CheckCXXCompilerFlag)

set(TWISTERFORGE_OFFLOAD "AUTO" CACHE STRING
  "OpenMP target offload of the particle kernels: AUTO (when it compiles and links), ON (required) or OFF")
set_property(CACHE TWISTERFORGE_OFFLOAD PROPERTY STRINGS AUTO ON OFF)
set(TWISTERFORGE_OFFLOAD_TARGET "nvptx-none" CACHE STRING
  "Offload target of -foffload= for TWISTERFORGE_OFFLOAD (GCC)")

string(TOUPPER "${TWISTERFORGE_OFFLOAD}" _tf_offload_mode)
if(_tf_offload_mode MATCHES "^(ON|YES|TRUE|Y|1)$")
  set(_tf_offload_mode ON)
elseif(_tf_offload_mode MATCHES "^(OFF|NO|FALSE|N|0)$")
  set(_tf_offload_mode OFF)
elseif(NOT _tf_offload_mode STREQUAL "AUTO")
  message(FATAL_ERROR
    "TWISTERFORGE_OFFLOAD = \"${TWISTERFORGE_OFFLOAD}\": allowed values are AUTO, ON, OFF")
endif()

set(TWISTERFORGE_OFFLOAD_ENABLED FALSE)
set(TWISTERFORGE_OFFLOAD_COMPILE_OPTIONS "")
set(TWISTERFORGE_OFFLOAD_LINK_OPTIONS "")
set(_tf_offload_why "")

if(_tf_offload_mode STREQUAL "OFF")
  set(_tf_offload_why "TWISTERFORGE_OFFLOAD=OFF")
elseif(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_tf_offload_why "the flags are GCC's and the compiler is ${CMAKE_CXX_COMPILER_ID}")
else()
  set(_tf_compile -fopenmp -foffload=${TWISTERFORGE_OFFLOAD_TARGET})
  set(_tf_link -fopenmp -foffload=${TWISTERFORGE_OFFLOAD_TARGET} -foffload-options=-lm)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    list(APPEND _tf_link -Wl,-z,notext)
  endif()
  # The check program: a target region calling libm, so that both the device compiler and the
  # device libm are exercised, compiled and linked into an executable.
  string(MAKE_C_IDENTIFIER "${TWISTERFORGE_OFFLOAD_TARGET}" _tf_target_id)
  set(_tf_result "TWISTERFORGE_OFFLOAD_WORKS_${_tf_target_id}")
  list(JOIN _tf_compile " " _tf_compile_string)
  set(CMAKE_REQUIRED_FLAGS "${_tf_compile_string}")
  set(CMAKE_REQUIRED_LINK_OPTIONS ${_tf_link})
  set(CMAKE_REQUIRED_QUIET ON)
  check_cxx_source_compiles([=[
#include <cmath>
#include <omp.h>
int main() {
  double a[64];
#pragma omp target teams distribute parallel for map(from : a[0 : 64])
  for (int i = 0; i < 64; ++i)
    a[i] = std::sqrt(double(i)) + std::sin(double(i));
  return a[1] > 0.0 && omp_get_num_devices() >= 0 ? 0 : 1;
}
]=] ${_tf_result})
  unset(CMAKE_REQUIRED_FLAGS)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  unset(CMAKE_REQUIRED_QUIET)
  if(${_tf_result})
    set(TWISTERFORGE_OFFLOAD_ENABLED TRUE)
    set(TWISTERFORGE_OFFLOAD_COMPILE_OPTIONS ${_tf_compile})
    set(TWISTERFORGE_OFFLOAD_LINK_OPTIONS ${_tf_link})
  else()
    set(_tf_offload_why
      "a test program did not compile and link with ${_tf_compile_string} -foffload-options=-lm (is the offload compiler for ${TWISTERFORGE_OFFLOAD_TARGET} installed? e.g. gcc-12-offload-nvptx)")
  endif()
endif()

if(NOT TWISTERFORGE_OFFLOAD_ENABLED)
  set(CMAKE_REQUIRED_QUIET ON)
  check_cxx_compiler_flag(-foffload=disable TWISTERFORGE_HAS_FOFFLOAD_DISABLE) # cached
  unset(CMAKE_REQUIRED_QUIET)
endif()

# Published as INTERNAL cache entries (rewritten at every configure), so that
# twisterforge_enable_offload sees them from any directory, not only the one that included
# this file.
set(TWISTERFORGE_OFFLOAD_ENABLED ${TWISTERFORGE_OFFLOAD_ENABLED} CACHE INTERNAL "")
set(TWISTERFORGE_OFFLOAD_COMPILE_OPTIONS "${TWISTERFORGE_OFFLOAD_COMPILE_OPTIONS}" CACHE INTERNAL "")
set(TWISTERFORGE_OFFLOAD_LINK_OPTIONS "${TWISTERFORGE_OFFLOAD_LINK_OPTIONS}" CACHE INTERNAL "")

if(TWISTERFORGE_OFFLOAD_ENABLED)
  message(STATUS "TwisterForge particle kernels: OpenMP target offload ON "
                 "(${TWISTERFORGE_OFFLOAD_TARGET}, TWISTERFORGE_OFFLOAD=${TWISTERFORGE_OFFLOAD})")
elseif(_tf_offload_mode STREQUAL "ON")
  message(FATAL_ERROR "TWISTERFORGE_OFFLOAD=ON, but offload does not work: ${_tf_offload_why}")
else()
  message(STATUS "TwisterForge particle kernels: host only, offload OFF (${_tf_offload_why})")
endif()

function(twisterforge_enable_offload target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -ffp-contract=off -fno-math-errno)
  endif()
  if(TWISTERFORGE_OFFLOAD_ENABLED)
    target_compile_options(${target} PRIVATE ${TWISTERFORGE_OFFLOAD_COMPILE_OPTIONS})
    target_compile_definitions(${target} PRIVATE TWISTERFORGE_OFFLOAD)
    target_link_options(${target} PUBLIC ${TWISTERFORGE_OFFLOAD_LINK_OPTIONS})
  elseif(TWISTERFORGE_HAS_FOFFLOAD_DISABLE)
    target_compile_options(${target} PRIVATE -foffload=disable)
    target_link_options(${target} PUBLIC -foffload=disable)
  endif()
endfunction()
