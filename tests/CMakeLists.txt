find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<lib>/<thing>_test.cpp becomes one executable linked to cinechaser::<lib>.
set(CINECHASER_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
foreach(lib core io world prediction preplanning smoothing pipeline simulation report apps)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${lib}_${name} ${src})
    if(TARGET cinechaser::${lib})
      target_link_libraries(${lib}_${name} PRIVATE cinechaser::${lib})
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/extra_deps.cmake)
      include(${CMAKE_CURRENT_SOURCE_DIR}/${lib}/extra_deps.cmake)
    endif()
    target_link_libraries(${lib}_${name} PRIVATE GTest::gtest_main GTest::gmock)
    target_include_directories(${lib}_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
    target_compile_options(${lib}_${name} PRIVATE -Wall -Wextra -Wshadow)
    target_compile_definitions(${lib}_${name} PRIVATE
      CINECHASER_TEST_DATA_DIR="${CINECHASER_TEST_DATA_DIR}"
      CINECHASER_SHARE_DIR="${CINECHASER_SHARE_DIR}"
      CINECHASER_SHARED_DATA_DIR="${CINECHASER_SHARED_DATA_DIR}"
      CINECHASER_BINARY_DIR="${CMAKE_BINARY_DIR}"
      CINECHASER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    gtest_discover_tests(${lib}_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endforeach()
endforeach()
