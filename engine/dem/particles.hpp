// The one owner of particle data: a struct of arrays, indexed 0..size()-1, templated on the
// dimension. Removing a particle moves the last one into its slot, so indices change; `id`
// stays with a particle for its whole life and keys its contact history.
#pragma once

#include <cstdint>
#include <numbers>
#include <vector>

#include "dem/vec.hpp"

namespace hopperflow::dem {

template <int Dim>
struct Particles {
  using V = Vec<Dim>;
  using Spin = typename Space<Dim>::Spin;

  std::vector<int> id;
  std::vector<V> x;                  // position, m
  std::vector<V> v;                  // velocity at the half step, m/s
  std::vector<Spin> omega;           // angular velocity at the half step, rad/s
  std::vector<V> force;              // N
  std::vector<Spin> torque;          // N m
  std::vector<double> radius;        // m
  std::vector<double> inv_mass;      // 1/kg
  std::vector<double> inv_inertia;   // 1/(kg m^2), solid sphere I = 2/5 m r^2
  std::vector<std::uint8_t> colour;  // 0 or 1, drawn at random for the pictures

  std::size_t size() const { return x.size(); }

  // Adds a sphere of the given radius (m) and density (kg/m^3) at rest.
  void add(int new_id, const V& position, double r, double density, std::uint8_t col) {
    const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    id.push_back(new_id);
    x.push_back(position);
    v.push_back(V::Zero());
    omega.push_back(Space<Dim>::zero_spin());
    force.push_back(V::Zero());
    torque.push_back(Space<Dim>::zero_spin());
    radius.push_back(r);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
    colour.push_back(col);
  }

  // Removes particle i by moving the last particle into its slot.
  void remove(std::size_t i) {
    const std::size_t last = size() - 1;
    auto move = [&](auto& a) {
      a[i] = a[last];
      a.pop_back();
    };
    move(id), move(x), move(v), move(omega), move(force), move(torque);
    move(radius), move(inv_mass), move(inv_inertia), move(colour);
  }
};

}  // namespace hopperflow::dem
