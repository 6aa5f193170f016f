# Boost.Math is header-only; Boost::headers brings its include path.
find_package(Boost 1.74 REQUIRED)
vehicles_module(experiment vehicles::sim Eigen3::Eigen Boost::headers fmt::fmt)
