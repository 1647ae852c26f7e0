#include "physics_world.h"

namespace foos::sim2d::detail {

namespace {

constexpr double S = kUnitsPerMetre;

b2Vec2 v(double x_m, double y_m) {
  return b2Vec2(static_cast<float>(x_m * S), static_cast<float>(y_m * S));
}

}  // namespace

PhysicsWorld::PhysicsWorld(const TableModel& m)
    : geometry_hash(m.geometry_hash), world(b2Vec2(0, 0)), listener_(active) {
  world.SetContactListener(&listener_);
  // Contacts are rebuilt every step (reset_ball), so there is nothing to warm-start from.
  world.SetWarmStarting(false);
  world.SetAllowSleeping(false);
  const TableConfig& c = m.config;

  // Walls: one loop around the field with a pocket behind each goal line. Box2D chains collide
  // on one side only (the right of each edge), so the loop runs clockwise to face inward.
  const double a = m.half_length_m, b = m.half_width_m, g = m.goal_half_width_m, p = m.goal_depth_m;
  const b2Vec2 loop[] = {v(-a, -b), v(-a, -g), v(-a - p, -g), v(-a - p, g), v(-a, g), v(-a, b),
                         v(a, b),   v(a, g),   v(a + p, g),   v(a + p, -g), v(a, -g), v(a, -b)};
  b2BodyDef wall_def;
  b2Body* walls = world.CreateBody(&wall_def);
  b2ChainShape chain;
  chain.CreateLoop(loop, sizeof loop / sizeof loop[0]);
  b2FixtureDef wf;
  wf.shape = &chain;
  wf.restitution = static_cast<float>(c.ball.wall_restitution);
  wf.friction = static_cast<float>(c.ball.wall_friction);
  wf.restitutionThreshold = static_cast<float>(0.005 * S);
  wf.userData.pointer = 0;
  walls->CreateFixture(&wf);

  // The ball: a bullet (continuous collision against figures and walls) without spin, since a
  // spin about z means nothing for a ball rolling on the field.
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.bullet = true;
  bd.fixedRotation = true;
  ball = world.CreateBody(&bd);
  ball_shape.m_radius = static_cast<float>(m.ball_radius_m * S);
  ball_def.shape = &ball_shape;
  const double area = M_PI * (m.ball_radius_m * S) * (m.ball_radius_m * S);
  ball_def.density = static_cast<float>(m.ball_mass_kg / area);  // so the mass is in kg
  ball_def.restitution = 0;  // Box2D takes the larger of the two: the wall's or figure's
  ball_def.friction = 1.0f;  // Box2D mixes sqrt(a * b): the other side's friction decides
  ball_def.restitutionThreshold = static_cast<float>(0.005 * S);
  ball_def.userData.pointer = kBallTag;
  ball_fixture = ball->CreateFixture(&ball_def);

  // Figures: kinematic boxes, placed and shaped every step from their rod.
  for (int i = 0; i < m.figure_count(); ++i) {
    b2BodyDef fd;
    fd.type = b2_kinematicBody;
    fd.position = v(m.rods[m.figures[i].rod].x_m, m.figures[i].y_on_rod_m);
    b2Body* body = world.CreateBody(&fd);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(m.foot_half_thickness_m * S),
                 static_cast<float>(m.foot_half_width_m * S));
    b2FixtureDef ff;
    ff.shape = &box;
    ff.restitution = static_cast<float>(c.ball.figure_restitution);
    ff.friction = static_cast<float>(c.ball.figure_friction);
    ff.restitutionThreshold = static_cast<float>(0.005 * S);
    ff.userData.pointer = static_cast<uintptr_t>(i + 1);
    figure_fixtures.push_back(body->CreateFixture(&ff));
    figures.push_back(body);
  }
  active.assign(m.figures.size(), 0);
}

void PhysicsWorld::reset_ball(double x_m, double y_m, double vx_mps, double vy_mps) {
  ball->DestroyFixture(ball_fixture);
  ball_fixture = ball->CreateFixture(&ball_def);
  ball->SetTransform(v(x_m, y_m), 0);
  ball->SetLinearVelocity(v(vx_mps, vy_mps));
  ball->SetAngularVelocity(0);
  ball->SetAwake(true);
}

void PhysicsWorld::Listener::PreSolve(b2Contact* contact, const b2Manifold*) {
  for (b2Fixture* f : {contact->GetFixtureA(), contact->GetFixtureB()}) {
    const uintptr_t tag = f->GetUserData().pointer;
    if (tag != 0 && tag != kBallTag && !active_[tag - 1]) contact->SetEnabled(false);
  }
}

PhysicsWorld& physics_world_for(const TableModel& model) {
  thread_local std::unique_ptr<PhysicsWorld> world;
  if (!world || world->geometry_hash != model.geometry_hash)
    world = std::make_unique<PhysicsWorld>(model);
  return *world;
}

}  // namespace foos::sim2d::detail
