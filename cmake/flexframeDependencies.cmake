# cmake/flexframeDependencies.cmake — finds what flexframe::solver links privately, SUNDIALS IDA
# (with its serial vector, sparse matrix and KLU linear solver) and SuiteSparse KLU, as one
# imported target flexframe_private::solver_deps. Debian's packages of both ship no CMake
# configuration, hence the search. Used by the build and by the installed flexframeConfig.cmake
# (a static flexframe::solver passes these libraries on to whoever links it).
#
# Sets flexframe_solver_deps_FOUND, and flexframe_solver_deps_MISSING to what was not found.
if(TARGET flexframe_private::solver_deps)
  set(flexframe_solver_deps_FOUND TRUE)
  return()
endif()
set(flexframe_solver_deps_MISSING "")
find_path(FLEXFRAME_SUNDIALS_INCLUDE_DIR ida/ida.h)
find_path(FLEXFRAME_KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse)
foreach(header SUNDIALS KLU)
  if(NOT FLEXFRAME_${header}_INCLUDE_DIR)
    list(APPEND flexframe_solver_deps_MISSING "${header} headers")
  endif()
endforeach()
set(_flexframe_solver_libs "")
foreach(lib sundials_ida sundials_nvecserial sundials_sunmatrixsparse sundials_sunlinsolklu klu)
  find_library(FLEXFRAME_LIB_${lib} ${lib})
  if(FLEXFRAME_LIB_${lib})
    list(APPEND _flexframe_solver_libs ${FLEXFRAME_LIB_${lib}})
  else()
    list(APPEND flexframe_solver_deps_MISSING "lib${lib}")
  endif()
endforeach()
if(flexframe_solver_deps_MISSING)
  set(flexframe_solver_deps_FOUND FALSE)
  list(JOIN flexframe_solver_deps_MISSING ", " flexframe_solver_deps_MISSING)
else()
  set(flexframe_solver_deps_FOUND TRUE)
  add_library(flexframe_private::solver_deps INTERFACE IMPORTED)
  set_target_properties(flexframe_private::solver_deps PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${FLEXFRAME_SUNDIALS_INCLUDE_DIR};${FLEXFRAME_KLU_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${_flexframe_solver_libs}")
endif()
unset(_flexframe_solver_libs)
