#pragma once
/// @file
/// Cohesion sub-models. Only the absent one exists yet; the capillary bridge of the CAP, GAMMA,
/// CAPVOL, CAPANG card is planned as a second type in this slot.

namespace dem::contact::cohesion
{
  /// Dry contacts: no attractive force beyond the contact.
  struct None
  {
    static constexpr const char *name = "none";
  };
} // namespace dem::contact::cohesion
