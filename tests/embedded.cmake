# Embedded checks (issue 15): stack budget, pedantic / freestanding builds, cross builds.
# Stack: every public function's worst case within tests/stack_budget.txt and not above
# the "stack: N B" mdq.h states for it; and the check itself fails on a too-small budget.
add_test(NAME lib_stack_budget
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/stack_budget.sh ${CMAKE_SOURCE_DIR}
                 --header ${CMAKE_SOURCE_DIR}/lib/mdq.h)
add_test(NAME lib_stack_budget_detects
         COMMAND sh -c "printf '* 1024\\n' > stack_tight.txt && STACK_BUDGET=stack_tight.txt ${CMAKE_CURRENT_SOURCE_DIR}/stack_budget.sh ${CMAKE_SOURCE_DIR} | grep -q 'OVER BUDGET  mdq_he_solve'"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# -std=c99 -pedantic -Werror -Wconversion -Wshadow -Wvla under gcc and clang, and
# -ffreestanding needing nothing but libm and mem* (tests/pedantic_build.sh).
add_test(NAME lib_pedantic_builds COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pedantic_build.sh ${CMAKE_SOURCE_DIR})
