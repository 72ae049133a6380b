# Cross toolchain for the Cortex-M4F ports (STM32G4 boards, and mps2-an386 under qemu).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "objcopy for .bin images")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size for the budget report")
# The compiler cannot link a hosted program without a board's startup code.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(LEG_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
# -fno-math-errno: nothing on the boards reads errno, and without it every sqrtf is a library
# call with an errno check instead of one vsqrt.f32 (about 4 % of a node tick, measured).
set(CMAKE_C_FLAGS_INIT
    "${LEG_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-common -fno-math-errno")
set(CMAKE_ASM_FLAGS_INIT "${LEG_CPU_FLAGS}")
# Release on the boards is -O2, not CMake's -O3 (which CMake would append to an _INIT value):
# with link-time optimisation (the cortex-m4 preset) it gives the best node tick per byte of
# flash (tests/target/bench_node).
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "C flags of Release builds (boards)")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${LEG_CPU_FLAGS} -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
