# Command-line programs built on orient.
add_subdirectory(orient-cli)
