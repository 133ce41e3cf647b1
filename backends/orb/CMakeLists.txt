# strux::orb: ORB features (OpenCV features2d) for the SLAM, converted at the edge into the
# plain strux::slam::FeatureFrame, so that the SLAM core itself has no OpenCV.
find_package(OpenCV 4 REQUIRED COMPONENTS features2d)
strux_add_library(NAME orb SOURCES orb_extractor.cpp
                  PUBLIC_DEPS strux::slam
                  PRIVATE_DEPS opencv_core opencv_imgproc opencv_features2d)
target_include_directories(strux_orb SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
