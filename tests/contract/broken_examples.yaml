# Entries of the broken test plugins (tests/plugins/) for test_contract_kit's run of
# gibbsflock_contract_tests: one entry per contract broken, in label order
# (broken_energy, broken_energy_2, ...).
broken_energy: [{fault: wrong_gradient}, {fault: overwrite}, {fault: nondeterministic}]
faulty_energy: [{mode: nan, x_from: -1.0e9}]
broken_sampler: [{fault: nondeterministic}, {fault: too_fast}]
overrun_sampler: [{capacity: 4, extra: 1}]
broken_obstacle: [{fault: closest_point}, {fault: small_bounds}, {fault: dynamic_nan}]
faulty_controller: [{mode: nan, from_step: 0}]
broken_controller: [{fault: nondeterministic}, {fault: allocates}]
broken_sensing: [{fault: hears_strangers}, {fault: order_dependent}, {fault: allocates}]
