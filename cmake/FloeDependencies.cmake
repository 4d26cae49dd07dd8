# Every dependency comes from a Debian 12 package. A missing one stops
# configure with the package to install (scripts/setup installs them all).

macro(floe_require found_var what package)
  if(NOT ${found_var})
    message(FATAL_ERROR "floe: ${what} not found. Install the Debian package '${package}' "
                        "(or run: sudo scripts/setup)")
  endif()
endmacro()

find_package(Eigen3 3.4 QUIET NO_MODULE)
floe_require(Eigen3_FOUND "Eigen 3.4" libeigen3-dev)

find_package(SUNDIALS QUIET)
floe_require(SUNDIALS_FOUND "SUNDIALS (CVODE)" libsundials-dev)

find_package(NLopt QUIET)
floe_require(NLopt_FOUND "NLopt" libnlopt-cxx-dev)

find_package(yaml-cpp QUIET)
floe_require(yaml-cpp_FOUND "yaml-cpp" libyaml-cpp-dev)
# Debian's yaml-cpp 0.7 exports the plain target name 'yaml-cpp'.
if(TARGET yaml-cpp::yaml-cpp)
  set(FLOE_YAML_TARGET yaml-cpp::yaml-cpp)
else()
  set(FLOE_YAML_TARGET yaml-cpp)
endif()

find_package(PkgConfig QUIET)
floe_require(PKG_CONFIG_FOUND "pkg-config" pkg-config)

pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
floe_require(IPOPT_FOUND "Ipopt" coinor-libipopt-dev)

# A newer LCM ships a CMake package; Debian's 1.3.1 ships only lcm.pc.
find_package(lcm QUIET CONFIG)
if(lcm_FOUND AND TARGET lcm::lcm)
  set(FLOE_LCM_TARGET lcm::lcm)
else()
  pkg_check_modules(LCM QUIET IMPORTED_TARGET lcm)
  if(NOT LCM_FOUND)
    pkg_check_modules(GLIB QUIET glib-2.0)
    if(NOT GLIB_FOUND)
      floe_require(GLIB_FOUND "glib-2.0 (needed by lcm.pc)" libglib2.0-dev)
    endif()
  endif()
  floe_require(LCM_FOUND "LCM" liblcm-dev)
  set(FLOE_LCM_TARGET PkgConfig::LCM)
endif()

find_program(LCM_GEN_EXECUTABLE lcm-gen)
floe_require(LCM_GEN_EXECUTABLE "lcm-gen" liblcm-bin)
find_program(LCM_LOGGER_EXECUTABLE lcm-logger)
floe_require(LCM_LOGGER_EXECUTABLE "lcm-logger" liblcm-bin)

find_package(Java 17 QUIET COMPONENTS Development)
floe_require(Java_FOUND "a JDK (javac, jar)" default-jdk-headless)
include(UseJava)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
floe_require(LCM_JAR "lcm.jar" liblcm-java)
find_file(JCHART2D_JAR jchart2d.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
floe_require(JCHART2D_JAR "jchart2d.jar" libjchart2d-java)

find_package(Threads REQUIRED)

if(FLOE_BUILD_TESTS)
  find_package(GTest QUIET)
  floe_require(GTest_FOUND "GoogleTest" libgtest-dev)
endif()
if(FLOE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  floe_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
endif()
