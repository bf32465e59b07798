// grainpack: generate and analyse random packings of spheres, ellipsoids and poly-ellipsoids.
#include "commands.hpp"

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"grainpack: random packings of spheres, ellipsoids and poly-ellipsoids"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "grainpack 0.1.0");
  namespace gc = grainpack::cli;
  // One line per subcommand (declared in commands.hpp, defined in cmd_<name>.cpp).
  gc::register_mesh_command(app);
  gc::register_export_command(app);
  gc::register_contact_command(app);
  gc::register_validate_contacts_command(app);
  gc::register_assemble_command(app);
  gc::register_analyze_command(app);
  gc::register_study_command(app);
  CLI::App* pack = app.add_subcommand("pack", "Pack an assembly: Monte Carlo (mc) or DEM deposition (dem)");
  pack->require_subcommand(1);
  gc::register_pack_mc_command(*pack);
  gc::register_pack_dem_command(*pack);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 runs subcommand callbacks inside parse(), so our UsageError never lands here.
    std::cerr << "grainpack: error: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const grainpack::cli::UsageError& e) {
    std::cerr << "grainpack: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "grainpack: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
