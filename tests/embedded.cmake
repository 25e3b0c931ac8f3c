# Embedded checks (docs/embedded.md): stack budget, pedantic / freestanding builds, cross builds.
# Stack: every public function's worst case within tests/stack_budget.txt and not above
# the "stack: N B" mdq.h states for it; and the check itself fails on a too-small budget.
add_test(NAME lib_stack_budget
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stack_budget.sh ${CMAKE_SOURCE_DIR}
                 --header ${CMAKE_SOURCE_DIR}/lib/mdq.h)
add_test(NAME lib_stack_budget_detects
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stack_budget_selftest.sh ${CMAKE_CURRENT_SOURCE_DIR})
# -std=c99 -pedantic -Werror -Wconversion -Wshadow -Wvla under gcc and clang, and
# -ffreestanding needing nothing but libm and mem* (tests/pedantic_build.sh).
add_test(NAME lib_pedantic_builds COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pedantic_build.sh ${CMAKE_SOURCE_DIR})
# Bare metal: libmdq.a for Cortex-M7 (double FPU) and Cortex-M4 (single FPU, double in
# software) with arm-none-eabi-gcc + newlib, and embedded/cortex-m/bare_test.c (exact and
# noisy calibrations with known answers) under qemu-system-arm with semihosting (~30 s each).
foreach(cpu cortex-m7 cortex-m4)
  add_test(NAME lib_baremetal_${cpu}
           COMMAND make -s -C ${CMAKE_SOURCE_DIR}/embedded/cortex-m CPU=${cpu}
                   O=${CMAKE_CURRENT_BINARY_DIR}/baremetal-${cpu} run)
endforeach()
