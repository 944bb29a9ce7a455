# Command-line contract of apps/ (label apps): help, version, and CLI11 parse
# errors mapped to exit 2.
set(expect_exit ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)
add_test(NAME cli.help COMMAND ${expect_exit} 0 $<TARGET_FILE:lctrack> --help)
add_test(NAME cli.version COMMAND ${expect_exit} 0 $<TARGET_FILE:lctrack> --version)
add_test(NAME cli.no_subcommand_is_usage_error COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack>)
add_test(NAME cli.unknown_flag_is_usage_error COMMAND ${expect_exit} 2 $<TARGET_FILE:lctrack> --no-such-flag)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "lctrack [0-9]+\\.[0-9]+\\.[0-9]+")
set_tests_properties(cli.help cli.version cli.no_subcommand_is_usage_error cli.unknown_flag_is_usage_error
                     PROPERTIES LABELS apps)
