// Fuzz target: a campaign file (optimizer/tuning/campaign_config: read_campaign_config), next to the scenario
// 03_pma_reference_1.yaml it may name. A campaign that loads must write a JSON that reads back to the same JSON.

#include <cstddef>
#include <cstdint>

#include "config/config_error.hpp"
#include "optimizer/tuning/campaign_config.hpp"
#include "tests/fuzz/fixtures.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  fuzz::fixture_dir();
  const std::filesystem::path file =
      fuzz::write_file("campaign.yaml", std::string_view(reinterpret_cast<const char*>(data), size));
  optimizer::CampaignConfig campaign;
  try {
    campaign = optimizer::read_campaign_config(file);
  } catch (const ConfigError&) {
    return 0;
  }
  const nlohmann::json j = optimizer::to_json(campaign);
  try {
    if (optimizer::to_json(optimizer::campaign_from_json(j, "campaign json")) != j) {
      fuzz::broken("the campaign's JSON reads back differently");
    }
  } catch (const ConfigError& e) {
    fuzz::broken(std::string("the campaign's JSON does not read back: ") + e.what());
  }
  return 0;
}
