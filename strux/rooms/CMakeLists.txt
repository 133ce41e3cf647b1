# strux::rooms: rooms, corridors and doors from the map's walls and floor (room-aware validation).
strux_add_library(NAME rooms SOURCES plan_geometry.cpp floor_plan.cpp outline.cpp corridors.cpp
                  doors.cpp room_validation.cpp room_detection.cpp
                  PUBLIC_DEPS strux::mapping)
