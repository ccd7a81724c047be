# core/global: global-level correspondence (thesis 4.1) on abstract connectivity graphs.
target_sources(metamorph_core PRIVATE graph.cpp constraint_tree.cpp candidates.cpp correspondence.cpp report.cpp)
