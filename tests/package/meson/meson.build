# A consumer of silo as a Meson subproject (README.md here says how to set
# one up; scripts/package-test.sh does it in a temporary copy).  The same
# dependency() lines would find an installed silo through pkg-config first;
# --force-fallback-for=silo,silo-formats makes Meson take the subproject.
project('silo_package_consumer', 'cpp',
  default_options: ['cpp_std=c++20', 'warning_level=2'])

silo_dep = dependency('silo', version: '>= 0.1', fallback: ['silo', 'silo_dep'])
silo_formats_dep = dependency('silo-formats', version: '>= 0.1', fallback: ['silo', 'silo_formats_dep'])

consumer_core = executable('consumer_core', '../main.cpp',
  cpp_args: '-DSILO_PACKAGE_CORE_ONLY',
  dependencies: silo_dep)
consumer_formats = executable('consumer_formats', '../main.cpp',
  dependencies: silo_formats_dep)
test('consumer_core', consumer_core)
test('consumer_formats', consumer_formats)
