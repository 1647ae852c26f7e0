// The Box2D world behind the ball's contacts with walls and blocking figures. It is scratch
// space, not state: step() writes the ball and the figures near it into the world, steps it and
// reads the ball back, so one world per thread serves every table of the same geometry.
#pragma once

#include <box2d/box2d.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "foos/sim2d/table_model.h"

namespace foos::sim2d::detail {

// Box2D is tuned for objects of 0.1 to 10 units; its contact skin (linear slop 5 mm at one unit
// per metre) would be a third of the ball's radius, so the world is built in centimetres.
inline constexpr double kUnitsPerMetre = 100.0;

class PhysicsWorld {
 public:
  explicit PhysicsWorld(const TableModel& model);
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // Drops every contact of the ball so the step's result depends on the state alone, not on
  // what the world did before (warm starts, contact order).
  void reset_ball(double x_m, double y_m, double vx_mps, double vy_mps);

  uint64_t geometry_hash;
  b2World world;
  b2Body* ball = nullptr;
  b2Fixture* ball_fixture = nullptr;
  b2FixtureDef ball_def;
  b2CircleShape ball_shape;
  std::vector<b2Body*> figures;
  std::vector<b2Fixture*> figure_fixtures;
  // Per figure: 1 while its foot reaches the ball's height this step; contacts with the others
  // are disabled. Read by the contact listener.
  std::vector<uint8_t> active;

 private:
  class Listener : public b2ContactListener {
   public:
    explicit Listener(const std::vector<uint8_t>& active) : active_(active) {}
    void PreSolve(b2Contact* contact, const b2Manifold* old_manifold) override;

   private:
    const std::vector<uint8_t>& active_;
  };
  Listener listener_;
};

// The calling thread's world for this model's geometry, built on first use.
PhysicsWorld& physics_world_for(const TableModel& model);

// Fixture user data: 0 walls, figure index + 1 for figures, kBallTag for the ball.
inline constexpr uintptr_t kBallTag = ~uintptr_t{0};

}  // namespace foos::sim2d::detail
