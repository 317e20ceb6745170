# End-to-end tests of the wmrid command line.
wmrid_test(test_cli_simulate SOURCES test_cli_simulate.cpp DEPS wmrid::datasets wmrid::test_cli)
add_dependencies(test_cli_simulate wmrid)
wmrid_test(test_compare_demo SOURCES test_compare_demo.cpp DEPS wmrid::control wmrid::datasets wmrid::test_cli)
add_dependencies(test_compare_demo wmrid)
wmrid_test(test_golden_cli SOURCES test_golden_cli.cpp DEPS wmrid::test_cli)
add_dependencies(test_golden_cli wmrid)
wmrid_test(test_cli_import SOURCES test_cli_import.cpp DEPS wmrid::datasets wmrid::test_cli)
add_dependencies(test_cli_import wmrid)
