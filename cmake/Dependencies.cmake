# Every dependency is a Debian 12 package installed by scripts/install-deps.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
# JSON for the CLI's --json output (Debian nlohmann-json3-dev).
find_package(nlohmann_json 3 REQUIRED)
# HL adds the dimension-scale API (H5DS) used for sweep grids.
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(Threads REQUIRED)
# Bullet in double precision: Debian ships it as the bullet-float64 pkg-config module.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
pkg_check_modules(PNG IMPORTED_TARGET libpng)
if(SKYRELAY_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(SKYRELAY_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
