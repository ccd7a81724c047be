target_sources(metamorph_core PRIVATE project.cpp json_reader.cpp document.cpp commands.cpp report.cpp)
