target_sources(metamorph_core PRIVATE region_mesh.cpp layout.cpp report.cpp)
