# Host tools. Each subfolder with a CMakeLists.txt is one tool.
ecodrive_add_child_directories()
