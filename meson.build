# Meson build of silo: the same targets as CMakeLists.txt, from the same
# source lists (lists/*.txt, fuzz/targets.txt), so the two builds cannot drift;
# scripts/test.sh checks that both report the same doctest test cases.
#
#   meson setup build-meson && meson test -C build-meson
#
# As a subproject: dependency('silo', fallback: ['silo', 'silo_dep']) (the
# header-only core) and dependency('silo-formats', fallback: ['silo',
# 'silo_formats_dep']): the names of the installed pkg-config files, so the
# same dependency() line finds an installed silo or falls back to the source
# (tests/package/meson); tests, tools and fuzzers are then never built, and
# nothing is installed (doctest's and ETL's pattern).  meson install (top
# level): headers, libsilo_formats.a, tools, silo.pc and silo-formats.pc.
# Sanitizers: -Db_sanitize=address,undefined
# (CMake: -DSILO_SANITIZE="address;undefined").
project('silo', 'cpp',
  version: files('VERSION'),
  meson_version: '>= 0.57.0',
  default_options: [
    'cpp_std=c++20',
    'buildtype=release',   # CMake's default build type is Release too
    'b_ndebug=if-release', # Release defines NDEBUG, as CMake does
    'warning_level=0',     # the warning flags are added per target below, as in CMake
  ])

fs = import('fs')
cpp = meson.get_compiler('cpp')
is_main = not meson.is_subproject()
src_root = meson.current_source_dir()
build_root = meson.current_build_dir()

# Non-blank lines of a list file that are not '#' comments (CMake: silo_read_lines).
list_lines = {}
foreach list_file : ['lists/formats.txt', 'lists/pipeline.txt', 'lists/tests.txt', 'lists/tools.txt', 'fuzz/targets.txt']
  lines = []
  foreach l : fs.read(list_file).split('\n')
    l = l.strip()
    if l != '' and not l.startswith('#')
      lines += l
    endif
  endforeach
  list_lines += {list_file: lines}
endforeach

warning_flags = ['-Wall', '-Wextra', '-Wpedantic', '-Wshadow', '-Wconversion', '-Wno-sign-conversion']
if cpp.get_id() == 'gcc' and cpp.version().version_compare('>=12') and cpp.version().version_compare('<13')
  # GCC 12 false positive on `"literal" + std::string(...)` at -O2 and above
  # (GCC bug 105329, fixed in 13).  Same rule in CMakeLists.txt.
  warning_flags += '-Wno-restrict'
endif
if get_option('warnings_as_errors')
  warning_flags += '-Werror'
endif

build_tests = is_main and get_option('tests')
build_tools = is_main and (get_option('tools') or build_tests) # the tests run the tools
build_fuzz = is_main and get_option('fuzz')
fuzz_engine = get_option('fuzz_engine')
if build_fuzz and fuzz_engine == 'libfuzzer'
  if cpp.get_id() != 'clang'
    error('fuzz_engine=libfuzzer needs clang (CXX=clang++ meson setup ...)')
  endif
  # Coverage instrumentation on everything (so the parsers guide the fuzzer);
  # the fuzzer runtime and its main() are linked into the fuzz targets only.
  add_project_arguments('-fsanitize=fuzzer-no-link,address,undefined', '-fno-sanitize-recover=all',
                        '-fno-omit-frame-pointer', language: 'cpp')
  add_project_link_arguments('-fsanitize=address,undefined', language: 'cpp')
endif

# System headers of dependencies are included as -isystem (as CMake does for
# imported targets), so our warning flags do not apply to them.
eigen_dep = dependency('eigen3', version: '>= 3.3', include_type: 'system')

# --- silo (silo_dep): the header-only core ---------------------------------------
silo_dep = declare_dependency(
  include_directories: include_directories('include'),
  dependencies: eigen_dep,
  version: meson.project_version())

# --- silo-formats: the file-format toolkit (may allocate) ------------------------
# glTF export: only tinygltf's header is used; formats/src/third_party_impl.cpp
# compiles its implementation with the project's stb (Debian's libtinygltf.so
# is not linked: it brings a second stb).  The implementation needs
# nlohmann_json, which libtinygltf-dev does not depend on.
if not cpp.has_header('tiny_gltf.h')
  error('tiny_gltf.h not found (Debian: apt-get install libtinygltf-dev; or scripts/install-deps.sh)')
endif
json_dep = dependency('nlohmann_json', version: '>= 3', include_type: 'system')
formats_inc = include_directories('formats/include')
silo_formats_lib = static_library('silo_formats',
  files(list_lines['lists/formats.txt']),
  include_directories: formats_inc,
  dependencies: [silo_dep, json_dep],
  cpp_args: warning_flags,
  implicit_include_directories: false,
  install: is_main)
silo_formats_dep = declare_dependency(
  link_with: silo_formats_lib,
  include_directories: formats_inc,
  dependencies: silo_dep,
  version: meson.project_version())

# The pipeline over a whole clip (allocates once per clip): clip_tracker.hpp, clip_outputs.hpp.
pipeline_inc = include_directories('pipeline/include')
silo_pipeline_lib = static_library('silo_pipeline',
  files(list_lines['lists/pipeline.txt']),
  include_directories: pipeline_inc,
  dependencies: [silo_formats_dep],
  cpp_args: warning_flags,
  implicit_include_directories: false,
  install: is_main)
silo_pipeline_dep = declare_dependency(
  link_with: silo_pipeline_lib,
  include_directories: pipeline_inc,
  dependencies: silo_formats_dep,
  version: meson.project_version())

# The pkg-config names (cmake/silo.pc.in, cmake/silo-formats.pc.in, cmake/silo-pipeline.pc.in).
meson.override_dependency('silo', silo_dep)
meson.override_dependency('silo-formats', silo_formats_dep)
meson.override_dependency('silo-pipeline', silo_pipeline_dep)

# --- install (top level only): the same files as CMake's install rules -----------
if is_main
  install_subdir('include/silo', install_dir: get_option('includedir'))
  install_subdir('formats/include/silo', install_dir: get_option('includedir'))
  install_subdir('pipeline/include/silo', install_dir: get_option('includedir'))
  # The .pc files come from CMake's templates (one source for both builds),
  # with the prefix found from the file's place (${pcfiledir}), as CMake's.
  pc_dir = get_option('libdir') / 'pkgconfig'
  pc_conf = configuration_data()
  if pc_dir.startswith('/')
    pc_conf.set('SILO_PC_PREFIX', get_option('prefix'))
  else
    up = []
    foreach part : pc_dir.split('/')
      up += '..'
    endforeach
    pc_conf.set('SILO_PC_PREFIX', '${pcfiledir}/' + '/'.join(up))
  endif
  foreach d : ['includedir', 'libdir']
    v = get_option(d)
    pc_conf.set('SILO_PC_' + d.to_upper(), v.startswith('/') ? v : '${prefix}/' + v)
  endforeach
  pc_conf.set('SILO_PC_VERSION', meson.project_version())
  foreach pc : ['silo', 'silo-formats', 'silo-pipeline']
    configure_file(input: 'cmake' / pc + '.pc.in', output: pc + '.pc', configuration: pc_conf,
                   format: 'cmake@', install_dir: pc_dir)
  endforeach
endif

# --- tools: <build>/tools/NAME, which is SILO_TOOLS_DIR in the tests --------------
tool_specs = []
foreach l : list_lines['lists/tools.txt']
  parts = l.split()
  tool_sources = []
  foreach part : parts
    if part != parts[0]
      tool_sources += part
    endif
  endforeach
  tool_specs += [[parts[0], files(tool_sources)]] # main.cpp first, then any further sources
endforeach
tool_targets = []
if build_tools
  # The tools' option parser (header-only, Debian's libcli11-dev); the library never uses it.
  cli11_dep = dependency('CLI11', version: '>= 2', include_type: 'system')
  subdir('tools') # only so that the tools land in <build>/tools, as with CMake
endif

# --- tests -------------------------------------------------------------------------
if build_tests
  doctest_dep = dependency('doctest', required: false, include_type: 'system')
  if not doctest_dep.found()
    # Debian's doctest-dev has no .pc file; the CMake package is normally found
    # above, and the header alone is enough.
    if not cpp.has_header('doctest/doctest.h')
      error('doctest not found (Debian: apt-get install doctest-dev; or scripts/install-deps.sh)')
    endif
    doctest_dep = declare_dependency()
  endif
  silo_tests = executable('silo-tests',
    files(list_lines['lists/tests.txt']),
    include_directories: include_directories('tests'),
    dependencies: [silo_pipeline_dep, doctest_dep, json_dep],
    # Absolute paths, so tests never depend on the working directory.
    cpp_args: warning_flags + [
      '-DSILO_SOURCE_DIR="@0@"'.format(src_root),
      '-DSILO_TOOLS_DIR="@0@"'.format(build_root / 'tools'),
    ],
    implicit_include_directories: false)
  test('silo-tests', silo_tests, depends: tool_targets, timeout: 900)
endif

# --- fuzz harnesses: <build>/fuzz/fuzz_NAME (see fuzz/meson.build) ------------------
if build_fuzz
  subdir('fuzz')
endif

summary({
  'tests': build_tests,
  'tools': build_tools,
  'fuzz': build_fuzz ? fuzz_engine : false,
  'warnings as errors': get_option('warnings_as_errors'),
}, section: 'Targets')
