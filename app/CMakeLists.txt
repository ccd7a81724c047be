find_package(CLI11 REQUIRED)

# metamorph-cli: the batch tool and the second user of the core (STYLE.md §1). Each subcommand lives
# in its own app/cli/cmd_*.cpp and registers itself (app/cli/command.h).
file(GLOB mm_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(metamorph-cli ${mm_cli_sources} common/large_pages.cpp)
target_link_libraries(metamorph-cli PRIVATE metamorph::core CLI11::CLI11)

if(TARGET metamorph_gui)
  add_executable(metamorph editor/main.cpp common/large_pages.cpp)
  target_link_libraries(metamorph PRIVATE metamorph::gui CLI11::CLI11)
endif()
