target_sources(metamorph_core PRIVATE decomposition.cpp)
