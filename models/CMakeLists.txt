# Header-only: the one physical model, templated on the scalar type.
include(GNUInstallDirs)
wmrid_layer(NAME models INTERFACE DEPS Eigen3::Eigen Boost::headers)
