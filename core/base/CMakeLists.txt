target_sources(metamorph_core PRIVATE error.cpp)
