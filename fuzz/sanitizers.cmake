# Sanitizer flags for the fuzz build (-DGW_FUZZ=ON with clang, scripts/fuzz.sh). Included by the
# root CMakeLists.txt before pipeline/, so that every project library in that tree is built with
# AddressSanitizer, UndefinedBehaviorSanitizer and libFuzzer's coverage; Qt, PCL and OpenCV are
# the system's uninstrumented libraries.
add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)
