# Physics validation: each case names its closed-form result and tolerance (label `validation`).
# No case takes over ~20 s on the 2-core machine when it is not shared (the whole label: 26 s), so
# none carries the `slow` label.
plantdem_add_test(NAME test_validation_impact LABELS validation SOURCES test_impact.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_friction LABELS validation SOURCES test_friction.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_jkr LABELS validation SOURCES test_jkr.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_bonds LABELS validation SOURCES test_bonds.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_bond_timestep LABELS validation SOURCES test_bond_timestep.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_clump LABELS validation SOURCES test_clump.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_energy LABELS validation SOURCES test_energy.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_determinism LABELS validation SOURCES test_determinism.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_scenarios LABELS validation SOURCES test_scenarios.cpp LIBS plantdem_scenario)
# Virtual three-point bending: 5-17 s per case on a loaded machine, about 40 s together.
plantdem_add_test(NAME test_validation_bend LABELS validation SOURCES test_bend.cpp LIBS plantdem_bend)
# Checkpoint/restart and the run's HDF5/XDMF output; runs `plantdem run` too. The XDMF case parses the
# sidecar with expat when it is installed (Debian: libexpat1-dev), else it is skipped.
plantdem_add_test(NAME test_validation_checkpoint LABELS validation SOURCES test_checkpoint.cpp
  LIBS plantdem_scenario plantdem_io HDF5::HDF5 nlohmann_json::nlohmann_json)
add_dependencies(test_validation_checkpoint plantdem)
find_package(EXPAT QUIET)
if(EXPAT_FOUND)
  target_link_libraries(test_validation_checkpoint PRIVATE EXPAT::EXPAT)
  target_compile_definitions(test_validation_checkpoint PRIVATE PLANTDEM_HAVE_EXPAT=1)
endif()
plantdem_add_test(NAME test_validation_mesh_geometry LABELS validation SOURCES test_mesh_geometry.cpp LIBS plantdem_scenario)
plantdem_add_test(NAME test_validation_effects LABELS validation SOURCES test_effects.cpp LIBS plantdem_effects)
# The effects' pull hooks (pull/hooks/) on small worlds against closed forms.
plantdem_add_test(NAME test_validation_effect_hooks LABELS validation SOURCES test_effect_hooks.cpp LIBS plantdem_pull)
# A fixed hash of one short pull and its bed (and the same hash after a resume): about 10 s.
plantdem_add_test(NAME test_validation_pull_hash LABELS validation SOURCES test_pull_hash.cpp LIBS plantdem_pull)
# Sleeping soil (the active zone): a sleeping sphere as a fixed Hertz target, bits with and without it.
plantdem_add_test(NAME test_validation_active_zone LABELS validation SOURCES test_active_zone.cpp LIBS plantdem_solver)
# Multiple time stepping of the bonds: the Verlet frequency of the substep, agreement with single steps.
plantdem_add_test(NAME test_validation_subcycle LABELS validation SOURCES test_subcycle.cpp LIBS plantdem_solver)
