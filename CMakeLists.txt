cmake_minimum_required(VERSION 3.16)
project(cinechaser VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CINECHASER_BUILD_TESTS "Build the unit tests" ON)
option(CINECHASER_BUILD_BENCH "Build the Google Benchmark programs" ON)

# Sanitizer build type: cmake -DCMAKE_BUILD_TYPE=Sanitize
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined"
    CACHE STRING "Flags for the ASan+UBSan build type")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined" CACHE STRING "")

find_package(MRPT 2.5 REQUIRED COMPONENTS maps graphs obs config poses system io serialization math
             containers nav kinematics tclap slam opengl)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(octomap REQUIRED)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(JPEG REQUIRED)  # the video's frames (libjpeg-turbo, which OpenCV uses too)

include(GNUInstallDirs)
set(CINECHASER_SHARE_DIR "${CMAKE_SOURCE_DIR}/share")
set(CINECHASER_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data")

# The libraries, bottom to top. A library may link only the libraries before it in this list;
# cinechaser_add_library stops the configuration when one names a library at or after itself.
set(CINECHASER_LIBRARIES core io world prediction preplanning smoothing pipeline simulation report)
# The three stages sit side by side: none of them may use another.
set(CINECHASER_STAGES prediction preplanning smoothing)

# cinechaser_add_library(<name> DEPS <targets...>)
# Sources: libs/<name>/src/*.cpp; public headers: libs/<name>/include/cinechaser/<name>/.
function(cinechaser_add_library name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  list(FIND CINECHASER_LIBRARIES ${name} level)
  if(level LESS 0)
    message(FATAL_ERROR "cinechaser: library '${name}' is not in CINECHASER_LIBRARIES")
  endif()
  foreach(dep ${ARG_DEPS} ${ARG_PRIVATE_DEPS})
    if(dep MATCHES "^cinechaser::(.+)$")
      set(dep_name ${CMAKE_MATCH_1})
      list(FIND CINECHASER_LIBRARIES ${dep_name} dep_level)
      if(dep_level LESS 0 OR NOT dep_level LESS level)
        message(FATAL_ERROR "cinechaser: '${name}' may not link '${dep}': dependencies point down "
                            "the list ${CINECHASER_LIBRARIES}")
      endif()
      if(name IN_LIST CINECHASER_STAGES AND dep_name IN_LIST CINECHASER_STAGES)
        message(FATAL_ERROR "cinechaser: stage '${name}' may not link stage '${dep}'")
      endif()
    endif()
  endforeach()
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT srcs)
    message(STATUS "cinechaser: library '${name}' has no sources yet; skipped")
    return()
  endif()
  add_library(cinechaser_${name} ${srcs})
  add_library(cinechaser::${name} ALIAS cinechaser_${name})
  set_target_properties(cinechaser_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(cinechaser_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(cinechaser_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(cinechaser_${name} PRIVATE -Wall -Wextra -Wshadow)
  install(TARGETS cinechaser_${name} EXPORT cinechaserTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

foreach(lib ${CINECHASER_LIBRARIES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/libs/${lib}/CMakeLists.txt)  # CURRENT: fuzz/ adds this tree
    add_subdirectory(libs/${lib})
  endif()
endforeach()

add_subdirectory(apps)

if(CINECHASER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CINECHASER_BUILD_BENCH)
  add_subdirectory(bench)
endif()

install(EXPORT cinechaserTargets NAMESPACE cinechaser:: FILE cinechaserTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cinechaser)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/cinechaserConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cinechaserConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cinechaser)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cinechaserConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cinechaserConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cinechaserConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cinechaser)
install(DIRECTORY share/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cinechaser)
