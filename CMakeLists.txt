cmake_minimum_required(VERSION 3.25)
project(fleetmap VERSION 0.1.0 LANGUAGES C CXX)

# fleetmap: a fleet of agents that map their surroundings and share the maps
# over DDS. See README.md.

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(FLEETMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLEETMAP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLEETMAP_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)

if(FLEETMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Floating point gives the same bits on every machine and in every build: no
# fused multiply-add contraction. GCC's default (-ffp-contract=fast) fuses
# a * b + c wherever the target has FMA (-march=native, or the check stage's
# AVX-512 clone), and two copies of one formula would then differ in the last
# bit; the check stage must equal TransformVisibilityMap exactly
# (core/hexgrid/cell_mover.h).
add_compile_options(-ffp-contract=off)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(Protobuf REQUIRED)
find_package(absl REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)
# OctoMap (liboctomap-dev): .bt export of occupancy maps, and the ray-tracing
# baseline of bench/.
find_package(octomap REQUIRED)
if(FLEETMAP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(FLEETMAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Warnings are errors on project code only (generated code and third-party
# headers are included as SYSTEM).
# -Wno-stringop-overread: GCC 12 false positive inside Eigen's SSE code
# (Eigen::umeyama on 2-D matrices), GCC bug 105651. -Wno-maybe-uninitialized:
# GCC 12 false positives at -O2 inside absl::InlinedVector moves. -Wno-restrict:
# GCC 12 false positive on std::string concatenation at -O3, GCC bug 105329.
set(FLEETMAP_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Wno-stringop-overread -Wno-maybe-uninitialized -Wno-restrict -Werror)
function(fleetmap_warnings target)
  target_compile_options(${target} PRIVATE ${FLEETMAP_WARNINGS})
endfunction()

# The directory every config, example and DDS profile is looked up in when a
# binary is run from the build tree.
set(FLEETMAP_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# Installed (cmake --install BUILD --prefix PREFIX; docs/install.md): the
# binaries in PREFIX/bin, the shipped configuration in
# PREFIX/share/fleetmap/config, found from the binaries' own directory.
include(GNUInstallDirs)
set(FLEETMAP_INSTALL_CONFIG_DIR ${CMAKE_INSTALL_DATADIR}/fleetmap/config)
file(RELATIVE_PATH FLEETMAP_CONFIG_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/fleetmap/config)

add_subdirectory(idl)
add_subdirectory(core)
add_subdirectory(transport)
add_subdirectory(merger)
add_subdirectory(agent)
add_subdirectory(tools)
if(FLEETMAP_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(FLEETMAP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

install(TARGETS fleetmap fleetmap-agent fleetmap-merger RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY config/ DESTINATION ${FLEETMAP_INSTALL_CONFIG_DIR})
# The DDS types and the map and config schemas, for programs of one's own.
install(DIRECTORY idl/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fleetmap/idl
        FILES_MATCHING PATTERN "*.idl" PATTERN "*.proto")
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# A Debian package of the installed tree (docs/install.md):
#   cpack --config build/CPackConfig.cmake -G DEB -B OUTDIR
# Its dependencies are the shared libraries the binaries link, found by
# dpkg-shlibdeps.
set(CPACK_PACKAGE_NAME fleetmap)
set(CPACK_PACKAGE_VENDOR "fleetmap")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Fleets of agents that map transmitters and their visibility and merge the maps over DDS")
set(CPACK_PACKAGE_CONTACT "fleetmap developers")
set(CPACK_PACKAGE_INSTALL_DIRECTORY /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)
