# The compiled core (module ompl_exact._core), built by scikit-build-core at `pip install .`
# against the Pinocchio and coal C++ libraries of the cmeel wheels (libpinocchio, libcoal) that
# the `pin` and `coal` Python modules load. pyproject.toml pins their versions for the build to
# the runtime ones, so the ABI matches; the targets carry the compile definitions that must
# match the prebuilt libraries (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, COAL_HAS_* ...).
cmake_minimum_required(VERSION 3.18)
project(ompl_exact_core LANGUAGES NONE)
# Say what to install when there is no C++ compiler (pip would otherwise show CMake's generic error).
include(CheckLanguage)
check_language(CXX)
if(NOT CMAKE_CXX_COMPILER)
  message(FATAL_ERROR "ompl-exact: no C++17 compiler found. The compiled core is built at `pip install`; "
                      "install one (Debian/Ubuntu: apt-get install g++; Fedora: dnf install gcc-c++; "
                      "macOS: xcode-select --install) or point CXX at it, then run pip install again.")
endif()
enable_language(CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)

# Where the cmeel wheels put their CMake configs (site-packages/cmeel.prefix of the build env).
execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
                OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE cmeel_rc)
if(NOT cmeel_rc EQUAL 0 OR CMEEL_PREFIX STREQUAL "")
  message(FATAL_ERROR "ompl-exact: cannot locate the cmeel prefix (python -m cmeel cmake failed): the build "
                      "requirements libpinocchio and libcoal are missing from the build environment")
endif()
list(PREPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")

execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(nanobind CONFIG REQUIRED)
find_package(pinocchio REQUIRED)
find_package(coal REQUIRED)

nanobind_add_module(_core NB_STATIC NOMINSIZE NOSTRIP
  bindings.cpp world.cpp motion.cpp distance.cpp engine.cpp broad.cpp paths.cpp)
target_link_libraries(_core PRIVATE pinocchio::pinocchio_default coal::coal)
target_compile_options(_core PRIVATE -Wall -Wno-deprecated-declarations)
# The module lives in site-packages/ompl_exact/; the libraries in site-packages/cmeel.prefix/lib.
set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib" BUILD_WITH_INSTALL_RPATH ON)
install(TARGETS _core LIBRARY DESTINATION ompl_exact)
