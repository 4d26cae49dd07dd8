# Warnings for floe's own targets only (not for generated or third-party code).
add_library(floe_warnings INTERFACE)
target_compile_options(floe_warnings INTERFACE -Wall -Wextra -Wpedantic)
