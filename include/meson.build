# The version header, from the project version (the one version source).
v = meson.project_version().split('.')
version_conf = configuration_data()
version_conf.set('MAJOR', v[0])
version_conf.set('MINOR', v[1])
version_conf.set('PATCH', v[2])
version_conf.set('NUMBER', v[0].to_int() * 10000 + v[1].to_int() * 100 + v[2].to_int())
version_conf.set_quoted('VERSION', meson.project_version())
version_h = configure_file(input: 'drillcpp_version.h.in', output: 'drillcpp_version.h',
  configuration: version_conf)
