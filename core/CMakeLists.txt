rq_add_library(core SOURCES src/errors.cpp src/properties.cpp)
