add_subdirectory(sparse)
add_subdirectory(lista)
add_subdirectory(fcn)
