# Contention suites on plain std::threads (label: stress), run in every build and under TSan and ASan+UBSan.
swarmgrid_add_gtest(lockgrid_stress LABEL stress SERIAL
  SOURCES lockgrid_stress.cpp
  LIBS swarmgrid::lockgrid swarmgrid::testsupport Threads::Threads)
