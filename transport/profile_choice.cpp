// The deployment's XML profile and discovery servers, checked before any participant (transport_options.hpp).
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <tinyxml2.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "transport/transport_options.hpp"

namespace pma::net {

namespace {

std::string env(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? std::string() : std::string(value);
}

/// The participant profiles a file defines, in order, and the one marked as the default (empty: none).
struct ParticipantProfiles {
  std::vector<std::string> names;
  std::string default_name;
};

/// tinyxml2 first: it names the line of a syntax error, and the profile names are read from the same tree. Fast DDS
/// accepts <dds><profiles> and a root <profiles>.
ParticipantProfiles read_participant_profiles(const std::string& file, const std::string& what) {
  tinyxml2::XMLDocument document;
  if (document.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) {
    throw DdsError(what + ": not well-formed XML: " + document.ErrorStr());
  }
  const tinyxml2::XMLElement* root = document.RootElement();
  const tinyxml2::XMLElement* profiles = nullptr;
  if (root != nullptr && std::string_view(root->Name()) == "profiles") {
    profiles = root;
  } else if (root != nullptr && std::string_view(root->Name()) == "dds") {
    profiles = root->FirstChildElement("profiles");
  } else {
    throw DdsError(what + ": expected a Fast DDS profile file (root element <dds> or <profiles>), got <" +
                   std::string(root == nullptr ? "" : root->Name()) + ">");
  }
  ParticipantProfiles found;
  for (const tinyxml2::XMLElement* p = profiles == nullptr ? nullptr : profiles->FirstChildElement("participant");
       p != nullptr; p = p->NextSiblingElement("participant")) {
    const char* name = p->Attribute("profile_name");
    if (name == nullptr) continue;  // Fast DDS refuses it when it loads the file
    found.names.emplace_back(name);
    if (p->BoolAttribute("is_default_profile", false) && found.default_name.empty()) found.default_name = name;
  }
  return found;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text.empty() ? std::string("none") : text;
}

}  // namespace

void set_profile(const std::string& choice) {
  std::string file = choice;
  std::string name;
  std::error_code error;
  if (const auto at = choice.find('@'); at != std::string::npos && !std::filesystem::exists(choice, error)) {
    name = choice.substr(0, at);
    file = choice.substr(at + 1);
  }
  const std::filesystem::path absolute = std::filesystem::absolute(file, error);
  ::setenv(kProfilesFileEnv, (error ? std::filesystem::path(file) : absolute).c_str(), 1);
  if (name.empty()) {
    ::unsetenv(kProfileNameEnv);
  } else {
    ::setenv(kProfileNameEnv, name.c_str(), 1);
  }
}

ProfileChoice profile_choice() {
  ProfileChoice choice;
  choice.file = env(kProfilesFileEnv);
  const std::string name = env(kProfileNameEnv);
  choice.discovery_servers = env(kDiscoveryServerEnv);
  if (!choice.discovery_servers.empty()) {
    eprosima::fastdds::rtps::RemoteServerList_t servers;
    if (!eprosima::fastdds::rtps::load_environment_server_info(choice.discovery_servers, servers) || servers.empty()) {
      throw DdsError(std::string(kDiscoveryServerEnv) +
                     ": expected discovery servers as IPv4:PORT separated by semicolons (e.g. 127.0.0.1:11811), "
                     "got '" +
                     choice.discovery_servers + "'");
    }
  }
  if (choice.file.empty()) {
    if (!name.empty()) {
      throw DdsError(std::string("participant profile name '") + name + "' (" + kProfileNameEnv +
                     ") needs a profile file: --dds-profile NAME@FILE or " + kProfilesFileEnv);
    }
    return choice;
  }
  const std::string what = "profile file " + choice.file + " (--dds-profile or " + kProfilesFileEnv + ")";
  std::error_code error;
  if (!std::filesystem::is_regular_file(choice.file, error) || !std::ifstream(choice.file)) {
    throw DdsError(what + ": no such file, or not readable");
  }
  const ParticipantProfiles profiles = read_participant_profiles(choice.file, what);
  // Fast DDS keeps a file it parsed whole and skips it when asked again (its load_profiles() included).
  if (eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(choice.file) !=
      ReturnCode_t::RETCODE_OK) {
    eprosima::fastdds::dds::Log::Flush();  // its reason first, then ours
    throw DdsError(what + ": Fast DDS refused its content (its log above names the element)");
  }
  if (!name.empty()) {
    if (std::find(profiles.names.begin(), profiles.names.end(), name) == profiles.names.end()) {
      throw DdsError(what + ": no participant profile named '" + name + "' (--dds-profile NAME@FILE or " +
                     kProfileNameEnv + "); its participant profiles: " + joined(profiles.names));
    }
    choice.participant_profile = name;
  } else {
    choice.participant_profile = profiles.default_name;
  }
  return choice;
}

}  // namespace pma::net
