# escape_path_test reaches the escape fallback's private header (libs/pipeline/src/EscapePath.h).
target_include_directories(${lib}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/libs/pipeline/src)
