# The footage tests read the videos back with OpenCV's own decoder (videoio, for the tests only).
find_package(OpenCV REQUIRED COMPONENTS videoio)
target_link_libraries(${lib}_${name} PRIVATE opencv_videoio)
