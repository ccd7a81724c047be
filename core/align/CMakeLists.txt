# Automatic alignment of the target onto the source (issue 18): principal axes and symmetric ICP.
target_sources(metamorph_core PRIVATE align.cpp)
