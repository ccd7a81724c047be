target_sources(metamorph_core PRIVATE mesh.cpp load.cpp validate.cpp triangulate.cpp paths.cpp shapes.cpp)
