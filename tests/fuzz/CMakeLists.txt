# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (clang): built by the fuzz preset, run by scripts/fuzz.
add_executable(kobuki_parser_fuzz kobuki_parser_fuzz.cpp)
target_compile_options(kobuki_parser_fuzz PRIVATE ${FOLLOWD_WARNINGS} -fsanitize=fuzzer)
target_link_options(kobuki_parser_fuzz PRIVATE -fsanitize=fuzzer)
target_link_libraries(kobuki_parser_fuzz PRIVATE followd_drivers)
add_executable(jpeg_window_fuzz jpeg_window_fuzz.cpp)
target_compile_options(jpeg_window_fuzz PRIVATE ${FOLLOWD_WARNINGS} -fsanitize=fuzzer)
target_link_options(jpeg_window_fuzz PRIVATE -fsanitize=fuzzer)
target_link_libraries(jpeg_window_fuzz PRIVATE followd_drivers)
