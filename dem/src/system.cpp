#include <dem/core/error.h>
#include <dem/system/system.h>

namespace dem
{
  unsigned int System::add_material(const Material &m)
  {
    materials.push_back(m);
    return static_cast<unsigned int>(materials.size() - 1);
  }

  Index System::add_particle(const Vec3 &position, const double radius,
                             const unsigned int material_index, const Vec3 &velocity,
                             const MassConvention convention)
  {
    if (material_index >= materials.size())
      throw InvalidParameter("material index", material_index,
                             "0 <= index < " + std::to_string(materials.size()));
    return particles.add(position, radius, material_index, materials[material_index], convention,
                         velocity);
  }

  double System::mechanical_energy() const
  {
    double e = particles.kinetic_energy();
    for (Index i = 0; i < particles.n_particles(); ++i)
      if (particles.inverse_mass[i] != 0.0)
        e -= particles.mass[i] * gravity.dot(particles.position[i]);
    return e;
  }

  void System::validate() const
  {
    if (materials.empty())
      throw InvalidParameter("materials", "the scene defines no material");
    bool needs_bulk = false;
    if (contact.normal == NormalModel::linear_lsdyna)
      {
        needs_bulk = contact.particle.normk > 0.0;
        for (unsigned int w = 0; w < walls.n_walls(); ++w)
          needs_bulk = needs_bulk || walls.common(w).coupling.normk > 0.0;
      }
    for (const Material &m : materials)
      m.validate(needs_bulk);
    contact.particle.validate(contact.normal, "CONTROL_DISCRETE_ELEMENT");
    contact.capillary.validate();
    for (const PlaneWall &w : walls.planes)
      {
        w.validate();
        if (w.servo.active() && w.servo.area_from_planes())
          for (const int a : w.servo.area_planes)
            if (a < 0 || a >= static_cast<int>(walls.planes.size()))
              throw InvalidParameter("wall '" + w.name + "': servo area plane", a,
                                     "0 <= plane < " + std::to_string(walls.planes.size()) +
                                       " (all four set)");
      }
    for (const CylinderWall &w : walls.cylinders)
      w.validate();
    for (const MeshWall &w : walls.meshes)
      w.validate();
    for (unsigned int w = 0; w < walls.n_walls(); ++w)
      {
        const WallCommon &c = walls.common(w);
        const std::string ctx = "DEFINE_DE_TO_SURFACE_COUPLING of wall '" + c.name + "'";
        c.coupling.validate(contact.normal, ctx.c_str());
        if (c.material >= static_cast<int>(materials.size()))
          throw InvalidParameter(ctx + ": material", c.material,
                                 "-1 (rigid) or 0 <= material < " +
                                   std::to_string(materials.size()));
      }
    for (Index i = 0; i < particles.n_particles(); ++i)
      if (particles.material[i] >= materials.size())
        throw InvalidParameter("material of particle " + std::to_string(particles.id[i]),
                               particles.material[i],
                               "0 <= material < " + std::to_string(materials.size()));
  }
} // namespace dem
