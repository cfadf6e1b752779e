# Build file only (owned with the other build files): makes Meson put the tools
# in <build>/tools, the SILO_TOOLS_DIR of the tests.  The list is lists/tools.txt,
# read by the top-level meson.build.
foreach spec : tool_specs
  tool_targets += executable(spec[0], spec[1],
    dependencies: [silo_pipeline_dep, cli11_dep],
    include_directories: include_directories('.'),
    cpp_args: warning_flags,
    implicit_include_directories: false,
    install: true) # tools are built at the top level only
endforeach
