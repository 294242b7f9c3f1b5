// Writing and reading estimates.jsonl (rassl.estimate/1).
#include "core/formats/estimate_io.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/check.h"
#include "core/error.h"

namespace rassl {
namespace {

using Json = nlohmann::json;

std::optional<EstimateStatus> ParseStatus(const std::string& text) {
  for (EstimateStatus s : {EstimateStatus::kConverged, EstimateStatus::kTracking,
                           EstimateStatus::kNoSignal, EstimateStatus::kDiverged}) {
    if (ToString(s) == text) return s;
  }
  return std::nullopt;
}

}  // namespace

void WriteEstimateLine(std::ostream& out, const Estimate& estimate) {
  RASSL_CHECK_MSG(std::isfinite(estimate.time) && std::isfinite(estimate.generalized_variance) &&
                      std::isfinite(estimate.latency_ms),
                  "frame " << estimate.frame << " time " << estimate.time << " GV "
                           << estimate.generalized_variance << " latency " << estimate.latency_ms);
  // Keys in the order of interfaces.md: an ordered object keeps them.
  nlohmann::ordered_json root;
  root["schema"] = kEstimateSchema;
  root["frame"] = estimate.frame;
  root["time"] = estimate.time;
  root["status"] = std::string(ToString(estimate.status));
  // Position and covariance, or null.
  if (estimate.position) {
    RASSL_CHECK_MSG(estimate.position->allFinite(),
                    "frame " << estimate.frame << " position " << estimate.position->transpose());
    root["position"] = {estimate.position->x(), estimate.position->y(), estimate.position->z()};
  } else {
    root["position"] = nullptr;
  }
  if (estimate.covariance) {
    const Eigen::Matrix3d& c = *estimate.covariance;
    RASSL_CHECK_MSG(c.allFinite(), "frame " << estimate.frame << " covariance " << c);
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({c(r, 0), c(r, 1), c(r, 2)});
    root["covariance"] = std::move(rows);
  } else {
    root["covariance"] = nullptr;
  }
  root["generalized_variance"] = estimate.generalized_variance;
  root["iterations"] = estimate.iterations;
  root["paths"] = estimate.paths;
  root["latency_ms"] = estimate.latency_ms;
  out << root.dump() << '\n';
}

EstimateReader::EstimateReader(std::istream& in, std::string name)
    : in_(&in), name_(std::move(name)) {}

std::optional<Estimate> EstimateReader::Next() {
  std::string text;
  while (std::getline(*in_, text)) {
    ++line_;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    Json root;
    try {
      root = Json::parse(text);
    } catch (const Json::exception& e) {
      throw Error(name_, line_, std::string("not JSON: ") + e.what());
    }
    // Every key of rassl.estimate/1, with its type.
    try {
      if (root.at("schema").get<std::string>() != kEstimateSchema) {
        throw Error(name_, line_, "schema: must be \"" + std::string(kEstimateSchema) + "\"");
      }
      Estimate e;
      e.frame = root.at("frame").get<int64_t>();
      e.time = root.at("time").get<double>();
      const auto status = ParseStatus(root.at("status").get<std::string>());
      if (!status) throw Error(name_, line_, "status: unknown value");
      e.status = *status;
      if (!root.at("position").is_null()) {
        const auto p = root.at("position").get<std::vector<double>>();
        if (p.size() != 3) throw Error(name_, line_, "position: must have 3 numbers");
        e.position = Eigen::Vector3d(p[0], p[1], p[2]);
      }
      if (!root.at("covariance").is_null()) {
        const auto rows = root.at("covariance").get<std::vector<std::vector<double>>>();
        if (rows.size() != 3) throw Error(name_, line_, "covariance: must be 3x3");
        Eigen::Matrix3d c;
        for (int r = 0; r < 3; ++r) {
          if (rows[r].size() != 3) throw Error(name_, line_, "covariance: must be 3x3");
          for (int k = 0; k < 3; ++k) c(r, k) = rows[r][k];
        }
        e.covariance = c;
      }
      e.generalized_variance = root.at("generalized_variance").get<double>();
      e.iterations = root.at("iterations").get<int>();
      e.paths = root.at("paths").get<int>();
      e.latency_ms = root.at("latency_ms").get<double>();
      return e;
    } catch (const Json::exception& e) {
      throw Error(name_, line_, std::string("bad estimate: ") + e.what());
    }
  }
  return std::nullopt;
}

}  // namespace rassl
