#strux::detection : stage 1, the geometric estimator(organized region growing + RANSAC).
strux_add_library(
    NAME detection SOURCES plane_detector.cpp organized.cpp ransac.cpp PUBLIC_DEPS strux::geometry)
