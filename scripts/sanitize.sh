#!/usr/bin/env bash
# The whole ctest suite built with AddressSanitizer + UndefinedBehaviorSanitizer, into
# build-asan. Third-party noise is suppressed by name in test/sanitizers/*.supp (each entry says
# why); no check is switched off.
set -euo pipefail
cd "$(dirname "$0")/.."
supp="$(pwd)/test/sanitizers"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DPCL_IPD_SANITIZE=ON -DPCL_IPD_BUILD_TESTS=ON -DPCL_IPD_FUZZ_CASE_SECONDS=240 \
  > build-asan.log 2>&1 || { tail -30 build-asan.log; exit 1; }
cmake --build build-asan -j"$(nproc)" >> build-asan.log 2>&1 || { tail -30 build-asan.log; exit 1; }
# verify_asan_link_order=0: the viewer tests preload the GL driver ahead of the ASan runtime
# (test/viewer/CMakeLists.txt says why); the runtime still comes in as the programs' first
# dependency.
export ASAN_OPTIONS="detect_leaks=1:verify_asan_link_order=0:suppressions=$supp/asan.supp:print_suppressions=0"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
# install_and_find_package builds another project against the installed (sanitized) library
# without the sanitizer runtime; it checks packaging, which the release run covers.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -E '^install_and_find_package$'
echo "sanitizers: the suite passed under ASan + UBSan"
