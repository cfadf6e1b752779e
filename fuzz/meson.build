# Fuzz harnesses, one per line of fuzz/targets.txt (as in CMakeLists.txt):
# fuzz_NAME from fuzz/fuzz_NAME.cpp, in <build>/fuzz.  replay: linked with
# replay_main.cpp, and the test fuzz_NAME_corpus runs the seed corpus
# fuzz/corpus/NAME through it; libfuzzer: a real fuzzer, and the same test runs
# the corpus once (-runs=0).
foreach name : list_lines['fuzz/targets.txt']
  corpus = meson.current_source_dir() / 'corpus' / name
  if fuzz_engine == 'libfuzzer'
    exe = executable('fuzz_' + name, 'fuzz_' + name + '.cpp',
      dependencies: silo_formats_dep,
      cpp_args: warning_flags,
      link_args: ['-fsanitize=fuzzer'],
      implicit_include_directories: true)
    test('fuzz_' + name + '_corpus', exe, args: ['-runs=0', corpus], timeout: 300)
  else
    exe = executable('fuzz_' + name, 'fuzz_' + name + '.cpp', 'replay_main.cpp',
      dependencies: silo_formats_dep,
      cpp_args: warning_flags,
      implicit_include_directories: true)
    test('fuzz_' + name + '_corpus', exe, args: [corpus], timeout: 300)
  endif
endforeach
