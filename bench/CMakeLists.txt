find_package(benchmark REQUIRED)
# Every bench/<thing>_benchmark.cpp becomes one executable; bench/<thing>.cmake may add deps.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wshadow)
  target_compile_definitions(${name} PRIVATE
      CINECHASER_SHARE_DIR="${CINECHASER_SHARE_DIR}"
      CINECHASER_SHARED_DATA_DIR="${CINECHASER_SHARED_DATA_DIR}")
  string(REPLACE "_benchmark" "" stem ${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stem}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${stem}.cmake)
  endif()
endforeach()
