add_subdirectory(sparse)
add_subdirectory(lista)
