# The C library for CMake users: builds it with cargo (unless ASYMBOT_CARGO_BUILD is OFF, to
# install libraries already built) and installs the headers, libasymbot_c.a and .so, a
# pkg-config file and a CMake package config, so that after
#
#   cmake -S rust/c -B build/c && cmake --build build/c && cmake --install build/c --prefix PREFIX
#
# a project finds it with find_package(asymbot) (targets asymbot::asymbot, shared, and
# asymbot::asymbot_static) or pkg-config --cflags --libs asymbot (docs/embedding.md).
cmake_minimum_required(VERSION 3.16)

# the version is the crate's
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/Cargo.toml" _version_line REGEX "^version = ")
string(REGEX REPLACE "^version = \"([^\"]+)\".*" "\\1" _version "${_version_line}")
project(asymbot VERSION ${_version} DESCRIPTION "Kinematics and dynamics of the 2RSS+PPaP robot" LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

get_filename_component(ASYMBOT_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
# cargo's: CARGO_TARGET_DIR if set, else target/ at the root
if(DEFINED ENV{CARGO_TARGET_DIR})
  set(_target_dir "$ENV{CARGO_TARGET_DIR}")
else()
  set(_target_dir "${ASYMBOT_ROOT}/target")
endif()
set(ASYMBOT_CARGO_TARGET_DIR "${_target_dir}" CACHE PATH "cargo's target directory")
option(ASYMBOT_CARGO_BUILD "build the libraries with cargo (OFF: install the ones already built)" ON)
set(_libs "${ASYMBOT_CARGO_TARGET_DIR}/release")

if(ASYMBOT_CARGO_BUILD)
  find_program(CARGO cargo REQUIRED)
  add_custom_target(asymbot_c ALL
    COMMAND "${CARGO}" build --release --locked -p asymbot-c --target-dir "${ASYMBOT_CARGO_TARGET_DIR}"
    WORKING_DIRECTORY "${ASYMBOT_ROOT}" USES_TERMINAL VERBATIM)
endif()

# what a static link needs besides the library (rustc --print native-static-libs)
set(ASYMBOT_STATIC_LIBS "-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc")
string(REPLACE "-l" "" _static_libs "${ASYMBOT_STATIC_LIBS}")
string(REPLACE " " ";" ASYMBOT_STATIC_LINK_LIBRARIES "${_static_libs}")

install(FILES "${ASYMBOT_ROOT}/include/asymbot.h" "${ASYMBOT_ROOT}/include/asymbot.hpp"
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(FILES "${_libs}/libasymbot_c.a" DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(PROGRAMS "${_libs}/libasymbot_c.so" DESTINATION "${CMAKE_INSTALL_LIBDIR}")

# the pkg-config file finds the prefix from its own place (the prefix of `cmake --install
# --prefix` is not known when it is configured)
file(RELATIVE_PATH ASYMBOT_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" ASYMBOT_PC_TO_PREFIX "${ASYMBOT_PC_TO_PREFIX}")
configure_file(asymbot.pc.in asymbot.pc @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/asymbot.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

configure_package_config_file(asymbotConfig.cmake.in asymbotConfig.cmake
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/asymbot"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR)
write_basic_package_version_file(asymbotConfigVersion.cmake COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/asymbotConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/asymbotConfigVersion.cmake"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/asymbot")
