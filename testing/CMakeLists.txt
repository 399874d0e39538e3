# The plugin contract kit (README.md): gibbsflock::testing (builders, the
# allocation counter, the contract checks) and the gibbsflock_contract_tests
# executable (the contracts as GoogleTest suites over every plugin found).
# Installed with the package; a project runs it over its plugins with
# gibbsflock_add_contract_tests (cmake/GibbsflockContractTests.cmake).
add_library(gibbsflock_testing STATIC
  src/builders.cpp
  src/alloc_counter.cpp
  src/contracts.cpp
  src/contracts_energy.cpp
  src/contracts_sampler.cpp
  src/contracts_obstacle.cpp
  src/contracts_controller.cpp
  src/contracts_sensing.cpp
  src/contracts_params.cpp
  src/plugin_cases.cpp
  src/make.cpp)
add_library(gibbsflock::testing ALIAS gibbsflock_testing)
set_target_properties(gibbsflock_testing PROPERTIES EXPORT_NAME testing POSITION_INDEPENDENT_CODE ON)
target_include_directories(gibbsflock_testing PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The checks build plugins through the registry and validation and use the
# host's StaticWorld, so the kit links the host (plugins never link the kit).
target_link_libraries(gibbsflock_testing PUBLIC gibbsflock::gibbsflock)

add_executable(gibbsflock_contract_tests suites/contract_tests.cpp)
add_executable(gibbsflock::contract_tests ALIAS gibbsflock_contract_tests)
set_target_properties(gibbsflock_contract_tests PROPERTIES EXPORT_NAME contract_tests)
target_link_libraries(gibbsflock_contract_tests PRIVATE gibbsflock_testing GTest::gtest)

install(TARGETS gibbsflock_testing EXPORT gibbsflockTestingTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS gibbsflock_contract_tests EXPORT gibbsflockTestingTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/gibbsflock DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT gibbsflockTestingTargets NAMESPACE gibbsflock:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gibbsflock)
install(FILES ${PROJECT_SOURCE_DIR}/cmake/GibbsflockContractTests.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gibbsflock)
