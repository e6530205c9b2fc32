# Physics validation: each case names its closed-form result and tolerance (label `validation`).
# No case takes over ~20 s on the 2-core machine when it is not shared (the whole label: 26 s), so
# none carries the `slow` label.
plantdem_add_test(NAME test_validation_impact LABELS validation SOURCES test_impact.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_friction LABELS validation SOURCES test_friction.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_jkr LABELS validation SOURCES test_jkr.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_bonds LABELS validation SOURCES test_bonds.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_clump LABELS validation SOURCES test_clump.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_energy LABELS validation SOURCES test_energy.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_determinism LABELS validation SOURCES test_determinism.cpp LIBS plantdem_solver)
plantdem_add_test(NAME test_validation_scenarios LABELS validation SOURCES test_scenarios.cpp LIBS plantdem_scenario)
