project('drillcpp', ['c', 'cpp'],
  version: '1.10.0',  # the one version source: header macros, drillcpp_version_*(), wheel, soname
  license: 'MIT',
  meson_version: '>=1.1',
  default_options: ['cpp_std=c++17', 'c_std=c99', 'buildtype=release', 'warning_level=2', 'b_ndebug=if-release'])

eigen = dependency('eigen3', version: '>=3.4', include_type: 'system')
# toml++ reads case files in the core; compiled into the library header-only
# (includes only: no runtime dependency on libtomlplusplus).
tomlpp = dependency('tomlplusplus', version: '>=3.0').partial_dependency(includes: true)
threads = dependency('threads')
python_build = get_option('python')

core_sources = files(
  'cpp/schedule.cpp',
  'cpp/geometry.cpp',
  'cpp/survey.cpp',
  'cpp/kernels.cpp',
  'cpp/wave_solver.cpp',
  'cpp/top_drive.cpp',
  'cpp/bit.cpp',
  'cpp/params.cpp',
  'cpp/case_spec.cpp',
  'cpp/survey_csv.cpp',
  'cpp/case_loader.cpp',
  'cpp/model.cpp',
  'cpp/run_data.cpp',
  'cpp/simulator.cpp',
  'cpp/obs_input.cpp',
  'cpp/obs_health.cpp',
  'cpp/obs_supervisor.cpp',
  'cpp/obs_friction.cpp',
  'cpp/obs_laws.cpp',
  'cpp/obs_stepper.cpp',
  'cpp/observer.cpp',
  'cpp/operating_points.cpp',
  'cpp/string_at_depth.cpp',
  'cpp/rig_state.cpp',
)
subdir('include')  # drillcpp_version.h
inc = include_directories('include')
abi_major = meson.project_version().split('.')[0]
# -O3 and -fno-trapping-math let GCC vectorize the transport loop (no FP traps
# are used); no -ffast-math: NaN and infinity checks on inputs must survive.
# -ffp-contract=off: the AVX-512, AVX2 and baseline clones give identical results.
core_args = ['-O3', '-fno-trapping-math', '-ffp-contract=off']
# The kernels (cpp/kernels.cpp) are target_clones for AVX-512, AVX2 and the
# x86-64 baseline unless clones=false; cpu_level sets -march for the whole
# build (`make test` builds clones=false cpu_level=x86-64-v3 in build/v3 and
# runs the C++ and physics tests on it: docs/TESTING.md "Every instruction set").
if not get_option('clones')
  core_args += ['-DDRILLCPP_NO_CLONES']
endif
# -march for every target, not the core alone: Eigen's alignment (16 or 32
# bytes) must agree between the core and the code that frees its arrays.
if get_option('cpu_level') != ''
  add_project_arguments('-march=' + get_option('cpu_level'), language: ['c', 'cpp'])
endif

if python_build
  py = import('python').find_installation(pure: false)
  lib_dir = py.get_install_dir() / 'drillcpp'
else
  lib_dir = get_option('libdir')
endif

# The core as a static archive (C++ tests and the benchmark link it directly)
# and the shared library that exports only the C ABI.
core = static_library('drillcpp_core', core_sources, version_h,
  dependencies: [eigen, tomlpp], cpp_args: core_args, pic: true, include_directories: inc,
  gnu_symbol_visibility: 'hidden')
core_dep = declare_dependency(link_with: core, include_directories: [include_directories('cpp'), inc],
  dependencies: [eigen], sources: version_h)

# Only drillcpp_* is exported (version script); the soname carries the ABI major.
version_script = meson.current_source_dir() / 'cpp/drillcpp.map'
libdrillcpp = shared_library('drillcpp', 'cpp/capi.cpp', version_h,
  include_directories: inc,
  dependencies: [eigen],
  link_whole: core,
  cpp_args: core_args + ['-DDRILLCPP_BUILDING'],
  link_args: ['-Wl,--version-script=' + version_script],
  link_depends: 'cpp/drillcpp.map',
  gnu_symbol_visibility: 'hidden',
  kwargs: python_build ? {} : {'version': meson.project_version(), 'soversion': abi_major},
  install: true,
  install_dir: lib_dir)

drillcpp_dep = declare_dependency(link_with: libdrillcpp, include_directories: inc, sources: version_h)

if python_build
  py.install_sources(
    files('python/drillcpp/__init__.py', 'python/drillcpp/__main__.py', 'python/drillcpp/py.typed',
          'python/drillcpp/_ffi.py', 'python/drillcpp/_table.py', 'python/drillcpp/_handle.py',
          'python/drillcpp/_stream.py', 'python/drillcpp/_tasks.py', 'python/drillcpp/units.py',
          'python/drillcpp/case.py', 'python/drillcpp/reference.py', 'python/drillcpp/simulator.py',
          'python/drillcpp/observer.py', 'python/drillcpp/operating_points.py', 'python/drillcpp/formation.py',
          'python/drillcpp/rigstate.py', 'python/drillcpp/friction.py', 'python/drillcpp/plotting.py',
          'python/drillcpp/rig_log.py', 'python/drillcpp/_state.py', 'python/drillcpp/depth_follow.py',
          'python/drillcpp/estimate.py', 'python/drillcpp/sweeps.py', 'python/drillcpp/demo.py',
          'python/drillcpp/wits0_out.py', 'python/drillcpp/dashboard_feed.py', 'python/drillcpp/dashboard_replay.py',
          'python/drillcpp/dashboard.py', 'python/drillcpp/cli_wits0.py', 'python/drillcpp/cli_dashboard.py',
          'python/drillcpp/cli.py'),
    subdir: 'drillcpp')
  py.install_sources(
    files('python/drillcpp/io/__init__.py', 'python/drillcpp/io/channels.py', 'python/drillcpp/io/log.py',
          'python/drillcpp/io/csv.py', 'python/drillcpp/io/las.py', 'python/drillcpp/io/witsml.py',
          'python/drillcpp/io/writers.py', 'python/drillcpp/io/read.py', 'python/drillcpp/io/survey.py',
          'python/drillcpp/io/wits0.py', 'python/drillcpp/io/wits0_server.py', 'python/drillcpp/io/wits0_source.py'),
    subdir: 'drillcpp/io')
  install_data('include/drillcpp.h', install_dir: lib_dir)
  install_data(version_h, install_dir: lib_dir)
  install_subdir('cases', install_dir: lib_dir)
  # The dashboard's page (html, js, css): package data beside the modules (docs/DASHBOARD.md); the
  # list of modules above is of .py files only (tests/test_python_api.py), these are checked by
  # tests/test_dashboard.py.
  install_subdir('python/drillcpp' / 'dashboard_static', install_dir: lib_dir)
else
  install_headers('include/drillcpp.h', version_h)
  pkg = import('pkgconfig')
  pkg.generate(libdrillcpp,
    name: 'drillcpp',
    description: 'Real-time torsional drill-string model with a self-tuning observer',
    subdirs: [])
  # C++ tests over the core (meson test).
  # The C ABI from plain C99: the shipped examples, built and run as tests
  # from the source root (observe.c reads its default case cases/well_b.toml
  # from the current directory).
  examples = {}
  foreach ex : ['simulate', 'observe', 'stream']
    examples += {ex: executable('example_' + ex, 'examples/' + ex + '.c',
      dependencies: drillcpp_dep, link_args: ['-lm'], c_args: ['-Wall', '-Wextra', '-pedantic'])}
    test('c_example_' + ex, examples[ex], workdir: meson.project_source_root(), suite: 'c')
  endforeach
  # WITS0 frames in C (examples/wits0_stdin.c) on the shipped frame file.
  examples += {'wits0_stdin': executable('example_wits0_stdin', 'examples/wits0_stdin.c',
    dependencies: drillcpp_dep, link_args: ['-lm'], c_args: ['-Wall', '-Wextra', '-pedantic'])}
  test('c_example_wits0_stdin', examples['wits0_stdin'], workdir: meson.project_source_root(), suite: 'c',
    args: ['cases/paper_1750m.toml', 'examples/wits0/paper_1750m.wits0'])
  # A bad case file: exit status 1 and the core's one-line message on stderr.
  test('c_example_observe_bad_case', find_program('tests/cpp/test_bad_case.sh'),
    args: [examples['observe'], 'tests/data/bad_case.toml',
      'od_m = 5 m is beyond 1 m: an outer diameter beyond 1 m looks like inches: write od_in'],
    workdir: meson.project_source_root(), suite: 'c')
  # ABI growth: programs built against the header of the previous ABI minor
  # (tests/abi/1.0, never edited) run on this library: examples/simulate.c,
  # and the observer example as it was before ABI 1.2 added the case loader
  # (tests/abi/1.0/observe.c, a frozen copy: examples/observe.c now loads a
  # case file, which ABI 1.0 cannot).
  abi10_inc = include_directories('tests/abi/1.0')
  foreach ex, src : {'simulate': 'examples/simulate.c', 'observe': 'tests/abi/1.0/observe.c'}
    test('abi_1_0_' + ex, executable('abi_1_0_' + ex, src,
      include_directories: abi10_inc, link_with: libdrillcpp, link_args: ['-lm']),
      workdir: meson.project_source_root(), suite: 'c')
  endforeach
  test('symbols', find_program('tests/cpp/test_symbols.sh'),
    args: [libdrillcpp.full_path(), meson.project_source_root() / 'include/drillcpp.h', abi_major],
    depends: libdrillcpp, suite: 'c')
  t_noalloc = executable('test_no_alloc', 'tests/cpp/test_no_alloc.cpp',
    dependencies: [drillcpp_dep, eigen], cpp_args: ['-O2'])
  test('no_alloc', t_noalloc, suite: 'cpp')
  # The rig-state detector through the C ABI (docs/RIGSTATE.md).
  test('rig_state', executable('test_rig_state', 'tests/cpp/test_rig_state.cpp', dependencies: [drillcpp_dep]),
    suite: 'cpp')
  # Checkpoints under corruption: the C ABI's load, and the core's serialize
  # to map the payload's fields (tests/cpp/test_checkpoint.cpp).
  t_ckpt = executable('test_checkpoint', 'tests/cpp/test_checkpoint.cpp', dependencies: [core_dep, drillcpp_dep])
  test('checkpoint', t_ckpt, workdir: meson.project_source_root(), suite: 'cpp')
  # Every error path with malloc failing: a status, never an exception out of
  # the C ABI (interposes malloc, so not under a sanitizer's allocator).
  if get_option('b_sanitize') == 'none'
    test('nomem', executable('test_nomem', 'tests/cpp/test_nomem.cpp', dependencies: [drillcpp_dep, eigen],
      cpp_args: ['-O2']), suite: 'cpp')
  endif
  t_threads = executable('test_threads', 'tests/cpp/test_threads.cpp',
    dependencies: [drillcpp_dep, threads])
  test('threads', t_threads, suite: 'cpp')
  t_core = executable('test_core', 'tests/cpp/test_core.cpp', dependencies: [core_dep])
  test('core', t_core, suite: 'cpp')
  t_grid = executable('test_grid', 'tests/cpp/test_grid.cpp', dependencies: [core_dep])
  test('grid', t_grid, suite: 'cpp')
  # The ABI fuzz harness built with the normal compiler and a replay main():
  # every corpus input and every saved crash runs on each `meson test`.
  t_fuzz = executable('fuzz_abi_replay', 'tests/fuzz/fuzz_abi.cpp', 'tests/fuzz/replay_main.cpp',
    dependencies: [drillcpp_dep])
  test('fuzz_replay', t_fuzz, args: [meson.project_source_root() / 'tests/fuzz/corpus/abi',
    meson.project_source_root() / 'tests/fuzz/crashes/abi'], suite: 'cpp', timeout: 300)
  # The case-loader harness the same way: its corpus and saved crashes, and the
  # case inputs of the Python harness (tests/fuzz/crashes/case), from the
  # source root (a seed reads its survey file tests/data/stations.csv).
  t_fuzz_case = executable('fuzz_case_load_replay', 'tests/fuzz/fuzz_case_load.cpp', 'tests/fuzz/replay_main.cpp',
    dependencies: [drillcpp_dep])
  test('fuzz_case_load_replay', t_fuzz_case, args: ['tests/fuzz/corpus/case_load', 'tests/fuzz/crashes/case_load',
    'tests/fuzz/corpus/case', 'tests/fuzz/crashes/case'], workdir: meson.project_source_root(), suite: 'cpp',
    timeout: 300)
  # The checkpoint harness the same way (tests/fuzz/fuzz_checkpoint.cpp).
  t_fuzz_ckpt = executable('fuzz_checkpoint_replay', 'tests/fuzz/fuzz_checkpoint.cpp', 'tests/fuzz/replay_main.cpp',
    dependencies: [drillcpp_dep, core_dep])
  test('fuzz_checkpoint_replay', t_fuzz_ckpt, args: [meson.project_source_root() / 'tests/fuzz/corpus/checkpoint',
    meson.project_source_root() / 'tests/fuzz/crashes/checkpoint'], suite: 'cpp', timeout: 300)
  test('pkgconfig', find_program('tests/cpp/test_pkgconfig.sh'),
    args: [meson.project_source_root(), meson.project_build_root()], suite: 'c', timeout: 300)
  c_ref = static_library('c_reference', 'bench/c_reference.c', c_args: ['-O3', '-fno-trapping-math'])
  # The library's kernel against the hand-written C loop, and closed forms (meson test).
  t_ref = executable('test_reference', 'tests/cpp/test_reference.cpp', dependencies: [core_dep],
    link_with: c_ref, include_directories: include_directories('bench'))
  test('reference', t_ref, suite: 'cpp')
  # Each instruction-set level's kernels alone against the scalar reference
  # (exit 77, a skip, where this CPU lacks the level), and the clones as the
  # dispatcher picks them.
  kernel_args = ['-O3', '-fno-trapping-math', '-ffp-contract=off', '-DDRILLCPP_NO_CLONES']
  kernel_test_args = ['-O1', '-fno-tree-vectorize', '-ffp-contract=off']
  test('kernels_dispatched', executable('test_kernels_dispatched', 'tests/cpp/test_kernels.cpp',
    dependencies: [core_dep], cpp_args: kernel_test_args), suite: 'cpp')
  foreach level : ['x86-64', 'x86-64-v2', 'x86-64-v3', 'x86-64-v4']
    klib = static_library('kernels_' + level, 'cpp/kernels.cpp', cpp_args: kernel_args + ['-march=' + level])
    test('kernels_' + level, executable('test_kernels_' + level, 'tests/cpp/test_kernels.cpp',
      link_with: klib, include_directories: include_directories('cpp'),
      cpp_args: kernel_test_args + ['-DKERNEL_LEVEL="' + level + '"']), suite: 'cpp')
  endforeach
  bench_exe = executable('drillcpp_bench', 'bench/bench.cpp',
    dependencies: [core_dep], link_with: c_ref, cpp_args: ['-O3'])
  benchmark('bench', bench_exe)
  bench_obs = executable('drillcpp_bench_observer', 'bench/bench_observer.cpp', dependencies: [drillcpp_dep],
    cpp_args: ['-O2'])
  benchmark('bench_observer', bench_obs, args: [meson.project_source_root() / 'cases/paper_1750m.toml'])
endif
