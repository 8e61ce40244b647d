cmake_minimum_required(VERSION 3.18)
project(dcone VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

option(DCONE_WERROR "Treat warnings as errors" OFF)
option(DCONE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# Off by default: a binary built on one node must run on another (a login
# node's AVX-512 build dies with SIGILL on an older compute node).  On,
# the kernels use the build machine's vector width (docs/performance.md,
# "Kernels", gives the gain measured).
option(DCONE_NATIVE "Tune for the build machine (-march=native); the binary may not run on other CPUs" OFF)
# The fuzz build (docs/fuzzing.md, `make fuzz`): clang's libFuzzer with ASan
# and UBSan, in a build directory of its own; it builds the fuzz targets.
option(DCONE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)

set(DCONE_WARN -Wall -Wextra -Wshadow -Wmissing-prototypes -Wstrict-prototypes
    -Wpointer-arith -Wformat=2)
if(DCONE_WERROR)
  list(APPEND DCONE_WARN -Werror)
endif()
if(DCONE_NATIVE AND NOT DCONE_SANITIZE)
  add_compile_options(-march=native)
endif()
if(DCONE_SANITIZE)
  # float-cast-overflow: gcc's -fsanitize=undefined leaves out a double
  # converted to an int out of its range (clang's includes it), the kind of
  # defect fuzzing found in the cones.csv reader (docs/fuzzing.md)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(DCONE_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DCONE_FUZZ needs clang (libFuzzer), not ${CMAKE_C_COMPILER_ID}: "
            "configure with CC=clang (docs/fuzzing.md)")
  endif()
  add_compile_options(-O1 -g -fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L _XOPEN_SOURCE=700)
include(GNUInstallDirs)

find_package(OpenMP REQUIRED COMPONENTS C)
# the program's signal thread (cli/cli_stop.c) and the library's figure lock
# (src/plot/plot.c)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIB cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIB suitesparseconfig REQUIRED)
# LAPACK (dpotrf, dlauum) and BLAS for the dense separator of the two-domain
# factorization (src/linalg/split.c); the same libraries CHOLMOD calls.
find_package(LAPACK REQUIRED)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

file(GLOB_RECURSE DCONE_LIB_SRC CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.c)
# The figures' redraw scripts (src/plot/figscripts/*.py) as C strings, written
# next to each figure by src/plot/figscript.c: one generated source with
# dc_figscript_NAME[] for NAME.py (bytes, 0-terminated).
file(GLOB DCONE_FIGSCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/plot/figscripts/*.py)
set(DCONE_FIGSCRIPTS_C ${CMAKE_BINARY_DIR}/generated/figscripts.c)
string(REPLACE ";" "|" DCONE_FIGSCRIPTS_ARG "${DCONE_FIGSCRIPTS}")
add_custom_command(OUTPUT ${DCONE_FIGSCRIPTS_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${DCONE_FIGSCRIPTS_C} "-DIN=${DCONE_FIGSCRIPTS_ARG}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${DCONE_FIGSCRIPTS} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the figure scripts" VERBATIM)
# The library's objects, compiled once (position-independent) for both the
# static libdcone.a (`dcone`, which the program, tests and benchmarks link)
# and the shared libdcone.so (`dcone_shared`, which python/dcone loads and
# `make install` installs).
add_library(dcone_objects OBJECT ${DCONE_LIB_SRC} ${DCONE_FIGSCRIPTS_C})
set_target_properties(dcone_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(dcone STATIC $<TARGET_OBJECTS:dcone_objects>)
add_library(dcone_shared SHARED $<TARGET_OBJECTS:dcone_objects>)
set_target_properties(dcone_shared PROPERTIES OUTPUT_NAME dcone
                      VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(dcone_objects PRIVATE ${PROJECT_SOURCE_DIR}/src ${CHOLMOD_INCLUDE_DIR})
target_compile_options(dcone_objects PRIVATE ${DCONE_WARN})
# sqrt without errno (nothing here reads errno after a math function), so the
# force kernels' blocked loops vectorize (docs/performance.md, "Kernels").
target_compile_options(dcone_objects PRIVATE -fno-math-errno)
# The build's provenance (src/core/provenance.c, docs/output.md): the
# compiler, the flags that compile the library, and the git commit, which
# cmake/buildinfo.cmake reads again at every build into
# generated/dcone_buildinfo.h.
string(TOUPPER "${CMAKE_BUILD_TYPE}" DCONE_BUILD_TYPE_UC)
get_directory_property(DCONE_DIR_OPTIONS COMPILE_OPTIONS)
string(REPLACE ";" " " DCONE_DIR_OPTIONS "${DCONE_DIR_OPTIONS}")
set(DCONE_C_FLAGS_TEXT "${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${DCONE_BUILD_TYPE_UC}} ${CMAKE_C17_STANDARD_COMPILE_OPTION} ${DCONE_DIR_OPTIONS} -fno-math-errno ${CMAKE_C_COMPILE_OPTIONS_PIC} ${OpenMP_C_FLAGS}")
set(DCONE_BUILDINFO_H ${CMAKE_CURRENT_BINARY_DIR}/generated/dcone_buildinfo.h)
add_custom_target(dcone_buildinfo
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${DCONE_BUILDINFO_H}
          "-DCOMPILER=${CMAKE_C_COMPILER_ID} ${CMAKE_C_COMPILER_VERSION}"
          "-DBUILD_TYPE=${CMAKE_BUILD_TYPE}" "-DFLAGS=${DCONE_C_FLAGS_TEXT}"
          -P ${PROJECT_SOURCE_DIR}/cmake/buildinfo.cmake
  BYPRODUCTS ${DCONE_BUILDINFO_H}
  COMMENT "Reading the git commit of the build"
  VERBATIM)
add_dependencies(dcone_objects dcone_buildinfo)
target_include_directories(dcone_objects PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
foreach(lib dcone_objects dcone dcone_shared)
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${lib} PUBLIC OpenMP::OpenMP_C ${CHOLMOD_LIB} ${SUITESPARSECONFIG_LIB} ${LAPACK_LIBRARIES}
                        PkgConfig::CJSON PkgConfig::INIH m)
  # Figures are a feature of every run (src/plot/plot.c): PLplot is required.
  target_link_libraries(${lib} PUBLIC PkgConfig::PLPLOT Threads::Threads)
endforeach()

# libdcone.so -> libdcone.so.0 -> libdcone.so.0.1.0.  It exports exactly the
# names that the public headers (include/dcone/*.h) declare: a linker
# version script, generated here from those headers, lists every dc_*
# identifier they contain as global and makes everything else local, so the
# library's internal functions (src/*/*.h: dc_split_*, dc_json_*, ...) and
# the symbols of what it links stay out of its ABI (docs/python.md).
file(GLOB DCONE_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/dcone/*.h)
set(DCONE_EXPORTS "")
foreach(h ${DCONE_PUBLIC_HEADERS})
  file(READ ${h} text)
  string(REGEX MATCHALL "dc_[A-Za-z0-9_]+" names "${text}")
  list(APPEND DCONE_EXPORTS ${names})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${h})
endforeach()
list(REMOVE_DUPLICATES DCONE_EXPORTS)
list(SORT DCONE_EXPORTS)
list(JOIN DCONE_EXPORTS ";\n    " DCONE_EXPORT_LINES)
set(DCONE_VERSION_SCRIPT ${CMAKE_CURRENT_BINARY_DIR}/libdcone.map)
file(CONFIGURE OUTPUT ${DCONE_VERSION_SCRIPT}
     CONTENT "/* generated by CMakeLists.txt from include/dcone/*.h */\nDCONE_0 {\n  global:\n    ${DCONE_EXPORT_LINES};\n  local: *;\n};\n")
set_target_properties(dcone_shared PROPERTIES LINK_DEPENDS ${DCONE_VERSION_SCRIPT})
target_link_options(dcone_shared PRIVATE -Wl,--version-script=${DCONE_VERSION_SCRIPT}
                    -Wl,--no-undefined)

file(GLOB DCONE_CLI_SRC CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cli/*.c)
add_executable(dcone_cli ${DCONE_CLI_SRC})
set_target_properties(dcone_cli PROPERTIES OUTPUT_NAME dcone)
target_compile_options(dcone_cli PRIVATE ${DCONE_WARN})
# The program, the tests, the fuzz targets and the benchmarks are part of
# the project: they may include the library's internal headers (src/), which
# a user of libdcone does not see (include/dcone is the public API).
target_include_directories(dcone_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(dcone_cli PRIVATE dcone Threads::Threads)
# the library's internal headers (src/<folder>/<name>.h) too
target_include_directories(dcone_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)

# The manual pages and the bash completion are written by the program from
# the tables its -h texts come from (cli/cli_doc.c), so they cannot drift.
set(DCONE_MAN_PAGES ${CMAKE_CURRENT_BINARY_DIR}/man/dcone.1)
set(DCONE_MAN_COMMANDS "")
foreach(src ${DCONE_CLI_SRC})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^cmd_")
    string(REGEX REPLACE "^cmd_" "" cmd ${name})
    string(REPLACE "_" "-" cmd ${cmd})
    list(APPEND DCONE_MAN_COMMANDS ${cmd})
    list(APPEND DCONE_MAN_PAGES ${CMAKE_CURRENT_BINARY_DIR}/man/dcone-${cmd}.1)
  endif()
endforeach()
set(DCONE_MAN_STEPS COMMAND $<TARGET_FILE:dcone_cli> help --man > ${CMAKE_CURRENT_BINARY_DIR}/man/dcone.1)
foreach(cmd ${DCONE_MAN_COMMANDS})
  list(APPEND DCONE_MAN_STEPS COMMAND $<TARGET_FILE:dcone_cli> help --man ${cmd}
       > ${CMAKE_CURRENT_BINARY_DIR}/man/dcone-${cmd}.1)
endforeach()
add_custom_command(OUTPUT ${DCONE_MAN_PAGES} ${CMAKE_CURRENT_BINARY_DIR}/completion/dcone
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/man
          ${CMAKE_CURRENT_BINARY_DIR}/completion
  ${DCONE_MAN_STEPS}
  COMMAND $<TARGET_FILE:dcone_cli> help --completion bash > ${CMAKE_CURRENT_BINARY_DIR}/completion/dcone
  DEPENDS dcone_cli
  COMMENT "Writing the manual pages and the bash completion from dcone's -h texts"
  VERBATIM)
add_custom_target(dcone_doc ALL DEPENDS ${DCONE_MAN_PAGES} ${CMAKE_CURRENT_BINARY_DIR}/completion/dcone)

# pkg-config file: libdcone's flags for programs of others (docs/install.md)
file(RELATIVE_PATH DCONE_PC_UP /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(${PROJECT_SOURCE_DIR}/dcone.pc.in ${CMAKE_CURRENT_BINARY_DIR}/dcone.pc @ONLY)

# make install PREFIX=DIR, or cmake --install build --prefix DIR
install(TARGETS dcone_cli dcone dcone_shared
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
file(GLOB DCONE_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/dcone/*.h)
install(FILES ${DCONE_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dcone)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dcone.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES ${DCONE_MAN_PAGES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/completion/dcone
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
file(GLOB DCONE_DOCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE ${DCONE_DOCS}
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Tests: every tests/<group>/test_*.c is one CTest test labelled <group>.
# A test file adds labels of its own with a comment line such as
#   /* ctest-labels: slow */      or, in a shell test,   # ctest-labels: slow
# (`make test` leaves tests labelled slow out of its sanitizer pass).
enable_testing()
function(dcone_test_labels file group out)
  file(STRINGS ${file} marker REGEX "ctest-labels:" LIMIT_COUNT 1)
  set(labels ${group})
  if(marker)
    string(REGEX REPLACE ".*ctest-labels:[ \t]*([A-Za-z0-9_, -]*).*" "\\1" extra "${marker}")
    string(REGEX REPLACE "[ ,]+" ";" extra "${extra}")
    list(APPEND labels ${extra})
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  set(${out} ${labels} PARENT_SCOPE)
endfunction()
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
file(GLOB DCONE_TEST_SUPPORT CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/support/*.c)
foreach(group unit physics regression)
  file(GLOB tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${group}/test_*.c)
  foreach(t ${tests})
    get_filename_component(name ${t} NAME_WE)
    add_executable(${name} ${t} ${DCONE_TEST_SUPPORT})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support
                               ${PROJECT_SOURCE_DIR}/src ${CHOLMOD_INCLUDE_DIR})
    target_compile_options(${name} PRIVATE ${DCONE_WARN} -Wno-missing-prototypes)
    target_link_libraries(${name} PRIVATE dcone PkgConfig::CMOCKA)
    add_test(NAME ${group}/${name} COMMAND ${name})
    dcone_test_labels(${t} ${group} labels)
    set_tests_properties(${group}/${name} PROPERTIES LABELS "${labels}"
      ENVIRONMENT "DCONE_BIN=$<TARGET_FILE:dcone_cli>;DCONE_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0"
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endforeach()
# Shell-level tests of the program: tests/cli/*.sh
file(GLOB DCONE_SH_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/cli/*.sh)
foreach(t ${DCONE_SH_TESTS})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME cli/${name} COMMAND bash ${t})
  dcone_test_labels(${t} cli labels)
  # a shell test that cannot run here (a service that does not start) exits 77
  set_tests_properties(cli/${name} PROPERTIES LABELS "${labels}" SKIP_RETURN_CODE 77
    ENVIRONMENT "DCONE_BIN=$<TARGET_FILE:dcone_cli>;DCONE_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# The Python package's tests (tests/python/test_*.py, pytest) as one test,
# python/pytest, labelled python: tests/python/run_pytest.sh installs
# python/ into a scratch venv the documented way (docs/python.md) and runs
# pytest with libdcone.so and the program of this build.  Debian's python3
# (numpy, pandas, pytest are its packages; another python3 first on PATH,
# a pyenv one, need not have them); skipped (77) where it is absent.
if(EXISTS /usr/bin/python3)
  set(DCONE_PYTHON_DEFAULT /usr/bin/python3)
else()
  set(DCONE_PYTHON_DEFAULT python3)
endif()
set(DCONE_PYTHON ${DCONE_PYTHON_DEFAULT} CACHE STRING "The python3 of the Python tests")
add_test(NAME python/pytest COMMAND bash ${PROJECT_SOURCE_DIR}/tests/python/run_pytest.sh)
set_tests_properties(python/pytest PROPERTIES LABELS python SKIP_RETURN_CODE 77
  ENVIRONMENT "DCONE_PYTHON=${DCONE_PYTHON};DCONE_BIN=$<TARGET_FILE:dcone_cli>;DCONE_LIB=$<TARGET_FILE:dcone_shared>;DCONE_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Fuzz targets: tests/fuzz/fuzz_NAME.c, each an LLVMFuzzerTestOneInput over
# one reader (docs/fuzzing.md).  The fuzz build makes them libFuzzer
# programs (target fuzz_targets); every build links each with replay.c into
# replay_NAME, and the test fuzz/NAME replays tests/fuzz/corpus/NAME.
file(GLOB DCONE_FUZZ_TARGETS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_*.c)
if(DCONE_FUZZ)
  add_custom_target(fuzz_targets)
endif()
foreach(t ${DCONE_FUZZ_TARGETS})
  get_filename_component(name ${t} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" short ${name})
  set(exe replay_${short})
  if(DCONE_FUZZ)
    set(exe ${name})
  endif()
  add_executable(${exe} ${t} ${PROJECT_SOURCE_DIR}/tests/fuzz/input.c)
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${exe} PRIVATE ${DCONE_WARN})
  target_link_libraries(${exe} PRIVATE dcone)
  if(DCONE_FUZZ)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_targets ${exe})
  else()
    target_sources(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz/replay.c)
    # and tests/fuzz/regress/NAME: the inputs of the defects fuzzing found
    set(inputs ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${short})
    if(EXISTS ${PROJECT_SOURCE_DIR}/tests/fuzz/regress/${short})
      list(APPEND inputs ${PROJECT_SOURCE_DIR}/tests/fuzz/regress/${short})
    endif()
    add_test(NAME fuzz/${short} COMMAND ${exe} ${inputs})
    set_tests_properties(fuzz/${short} PROPERTIES LABELS fuzz
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
  endif()
endforeach()

# Benchmarks: bench/*.c, built but never run as tests.
file(GLOB DCONE_BENCH CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.c)
foreach(b ${DCONE_BENCH})
  get_filename_component(name ${b} NAME_WE)
  add_executable(${name} ${b})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${DCONE_WARN} -Wno-missing-prototypes)
  target_compile_definitions(${name} PRIVATE
    DCONE_BUILD_FLAGS="${CMAKE_BUILD_TYPE}: ${DCONE_C_FLAGS_TEXT}")
  target_link_libraries(${name} PRIVATE dcone)
endforeach()
# CHOLMOD's own settings, compared on the sheet's Hessian
target_include_directories(bench_factor PRIVATE ${CHOLMOD_INCLUDE_DIR})
# the buckling annulus that test_minimizers certifies, for its work figures
target_sources(bench_escape PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/annulus.c)
target_include_directories(bench_escape PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
