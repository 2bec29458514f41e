# twin/: the robot model (URDF via urdfdom, kinematics via orocos-kdl) and
# the operator's motion. urdfdom and KDL stay private to robot_model.cc.
safecell_module(safecell_twin
  SOURCES
    cell_world.cc
    euler_zyx.cc
    human_avatar.cc
    human_body.cc
    mesh.cc
    mesh_io.cc
    operator_script.cc
    robot_model.cc
    shape_builder.cc
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS urdfdom::urdfdom_model orocos_kdl::orocos_kdl assimp::assimp Bullet::Collision)
