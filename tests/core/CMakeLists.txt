# Unit tests of core/ (label unit): identities, finite differences, closed forms.
add_executable(core_tests
  se3_test.cpp
  plucker_test.cpp
  kinematics_test.cpp
  mechanism_test.cpp
)
foreach(extra constraints_test.cpp dof_test.cpp assembly_test.cpp pose_solver_test.cpp thread_pool_test.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${extra})
    target_sources(core_tests PRIVATE ${extra})
  endif()
endforeach()
target_link_libraries(core_tests PRIVATE lctrack_core lctrack_catch_main)
catch_discover_tests(core_tests PROPERTIES LABELS unit)
