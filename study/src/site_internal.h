#pragma once
// Internals of the study-site generator shared by site.cpp and site_mturk.cpp.
#include <string>
#include <string_view>

#include "pdm/common/text.h"
#include "pdm/study/plan.h"

namespace pdm::study::site_detail {

/// Placeholder address used in the MTurk files when no --site-url is given.
inline constexpr std::string_view kPlaceholderSiteUrl =
    "https://study.example.org/pdmkit-study/index.html";

/// HTML/XML escaping is common's (pdm/common/text.h).
using pdm::escape_html;
/// JSON string literal (with quotes) that is also safe inside an HTML <script> element.
std::string script_safe_json_string(std::string_view text);

/// site/mturk/batch_input.csv: slot,scenario,videos (videos joined by ';').
std::string batch_input_csv(const Plan& plan);
/// site/mturk/layout.html: a requester-website project layout that frames the site.
std::string mturk_layout_html(std::string_view site_url);
/// site/mturk/external_question.xml: ExternalQuestion for slot 1 (one HIT per slot via the API).
std::string external_question_xml(std::string_view site_url);

}  // namespace pdm::study::site_detail
