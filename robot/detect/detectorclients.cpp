#include "robot/detect/detectorclients.h"

#include "engine/http.h"
#include "engine/knowledgebase.h"
#include "engine/utf8.h"
#include "engine/vlm/annotatedview.h"
#include "engine/vlm/chatclient.h"
#include "engine/vlm/promptlibrary.h"

#include <QLoggingCategory>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>

Q_LOGGING_CATEGORY(lcDetect, "evlm.robot.detect", QtInfoMsg)

namespace evlm::detect {

namespace {

using nlohmann::json;

std::string shortQuote(const std::string& body) {
    std::string s = validUtf8(body.substr(0, 300));
    if (body.size() > 300)
        s += "…";
    return s;
}

json parseJson(const std::string& body, const std::string& what) {
    json j = json::parse(body, nullptr, false);
    if (j.is_discarded())
        throw DetectorError(what + " is not JSON: " + shortQuote(body));
    return j;
}

double number(const json& j, const char* key, const std::string& where) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_number())
        throw DetectorError(where + "." + key + " is missing or not a number");
    return it->get<double>();
}

std::string text(const json& j, const char* key, const std::string& where) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_string())
        throw DetectorError(where + "." + key + " is missing or not a string");
    return validUtf8(it->get<std::string>());
}

/// [x0, y0, x1, y1] as four numbers.
std::array<double, 4> corners(const json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 4)
        throw DetectorError(where + " is not four numbers [x0, y0, x1, y1]");
    std::array<double, 4> out{};
    for (std::size_t i = 0; i < 4; ++i) {
        if (!j[i].is_number())
            throw DetectorError(where + "[" + std::to_string(i) + "] is not a number");
        out[i] = j[i].get<double>();
    }
    return out;
}

std::string pngBase64(const cv::Mat& rgb) {
    return vlm::pngPart(rgb).base64;
}

} // namespace

std::optional<GroundingFormat> groundingFormatFromString(const std::string& name) {
    if (name == "qwen2.5-vl")
        return GroundingFormat::Qwen25Absolute;
    if (name == "qwen2-vl" || name == "qwen3-vl" || name == "normalised-1000")
        return GroundingFormat::Normalised1000;
    return std::nullopt;
}

std::string nameOf(GroundingFormat format) {
    return format == GroundingFormat::Qwen25Absolute ? "qwen2.5-vl" : "qwen2-vl";
}

cv::Size qwenResize(cv::Size image, int minPixels, int maxPixels) {
    constexpr double f = 28.0;
    const double h = std::max(1, image.height), w = std::max(1, image.width);
    double hb = std::max(f, std::round(h / f) * f);
    double wb = std::max(f, std::round(w / f) * f);
    if (hb * wb > maxPixels) {
        const double beta = std::sqrt(h * w / maxPixels);
        hb = std::max(f, std::floor(h / beta / f) * f);
        wb = std::max(f, std::floor(w / beta / f) * f);
    } else if (hb * wb < minPixels) {
        const double beta = std::sqrt(minPixels / (h * w));
        hb = std::ceil(h * beta / f) * f;
        wb = std::ceil(w * beta / f) * f;
    }
    return {static_cast<int>(wb), static_cast<int>(hb)};
}

// ---------------------------------------------------------------------------------------------
// Parsers

std::vector<RawInstance> parseGroundedSamAnswer(const std::string& body, cv::Size frame) {
    const json j = parseJson(body, "the answer");
    if (!j.is_object() || !j.contains("annotations") || !j["annotations"].is_array())
        throw DetectorError("the answer has no list 'annotations': " + shortQuote(body));
    if (j.contains("box_format") && j["box_format"].is_string() &&
        j["box_format"].get<std::string>() != "xyxy") {
        throw DetectorError("the answer's boxes are '" +
                            validUtf8(j["box_format"].get<std::string>()) +
                            "'; this client reads xyxy pixel corners");
    }
    std::vector<RawInstance> out;
    const json& list = j["annotations"];
    for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string where = "annotations[" + std::to_string(i) + "]";
        const json& a = list[i];
        if (!a.is_object())
            throw DetectorError(where + " is not an object");
        RawInstance r;
        r.label = text(a, "class_name", where);
        r.score = a.contains("score") ? number(a, "score", where) : 1.0;
        if (!a.contains("bbox"))
            throw DetectorError(where + ".bbox is missing");
        const auto b = corners(a["bbox"], where + ".bbox");
        r.x0 = b[0], r.y0 = b[1], r.x1 = b[2], r.y1 = b[3];
        if (a.contains("segmentation") && !a["segmentation"].is_null()) {
            try {
                r.mask = decodeCocoRle(a["segmentation"]);
            } catch (const DetectorError& e) {
                throw DetectorError(where + "." + e.what());
            }
            if (r.mask.rows != frame.height || r.mask.cols != frame.width) {
                throw DetectorError(
                    where + ".segmentation.size is [" + std::to_string(r.mask.rows) + ", " +
                    std::to_string(r.mask.cols) + "] for an image of [" +
                    std::to_string(frame.height) + ", " + std::to_string(frame.width) +
                    "]; the server must answer masks of the image it was sent");
            }
        }
        out.push_back(std::move(r));
    }
    return out;
}

std::vector<RawInstance> parseRoboflowBoxes(const std::string& body) {
    const json j = parseJson(body, "the answer");
    if (!j.is_object() || !j.contains("predictions") || !j["predictions"].is_array())
        throw DetectorError("the answer has no list 'predictions': " + shortQuote(body));
    std::vector<RawInstance> out;
    const json& list = j["predictions"];
    for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string where = "predictions[" + std::to_string(i) + "]";
        const json& p = list[i];
        if (!p.is_object())
            throw DetectorError(where + " is not an object");
        RawInstance r;
        r.label = text(p, "class", where);
        r.score = number(p, "confidence", where);
        const double x = number(p, "x", where), y = number(p, "y", where);
        const double w = number(p, "width", where), h = number(p, "height", where);
        if (w < 0 || h < 0)
            throw DetectorError(where + " has a negative width or height");
        r.x0 = x - w / 2, r.x1 = x + w / 2, r.y0 = y - h / 2, r.y1 = y + h / 2;
        out.push_back(std::move(r));
    }
    return out;
}

cv::Mat parseRoboflowSam2(const std::string& body, cv::Size frame) {
    const json j = parseJson(body, "SAM 2's answer");
    if (!j.is_object() || !j.contains("predictions") || !j["predictions"].is_array())
        throw DetectorError("SAM 2's answer has no list 'predictions': " + shortQuote(body));
    const json& list = j["predictions"];
    if (list.empty())
        return {};
    // The best-scored prediction: the prompt was one box.
    std::size_t best = 0;
    double bestScore = -1;
    for (std::size_t i = 0; i < list.size(); ++i) {
        if (!list[i].is_object())
            throw DetectorError("predictions[" + std::to_string(i) + "] is not an object");
        const double s = list[i].contains("confidence") && list[i]["confidence"].is_number()
                             ? list[i]["confidence"].get<double>()
                             : 0.0;
        if (s > bestScore) {
            bestScore = s;
            best = i;
        }
    }
    const std::string where = "predictions[" + std::to_string(best) + "].masks";
    const json& p = list[best];
    if (!p.contains("masks") || !p["masks"].is_array())
        throw DetectorError(where + " is missing or not a list of polygons");
    std::vector<std::vector<cv::Point2f>> polygons;
    for (const json& poly : p["masks"]) {
        if (!poly.is_array())
            throw DetectorError(where + " holds a polygon that is not a list of points");
        std::vector<cv::Point2f> pts;
        for (const json& pt : poly) {
            if (!pt.is_array() || pt.size() < 2 || !pt[0].is_number() || !pt[1].is_number())
                throw DetectorError(where + " holds a point that is not [x, y]");
            pts.emplace_back(pt[0].get<float>(), pt[1].get<float>());
        }
        polygons.push_back(std::move(pts));
    }
    return polygonMask(polygons, frame);
}

std::vector<RawInstance> parseGroundingAnswer(const std::string& answer, GroundingFormat format,
                                              cv::Size frame, cv::Size modelInput) {
    // The JSON inside a ```json fence when there is one, else the first list or object.
    std::string t = answer;
    if (const auto fence = t.find("```"); fence != std::string::npos) {
        auto start = t.find('\n', fence);
        const auto end = start == std::string::npos ? std::string::npos : t.find("```", start);
        if (start != std::string::npos && end != std::string::npos)
            t = t.substr(start + 1, end - start - 1);
    }
    const auto first = t.find_first_of("[{");
    if (first == std::string::npos)
        throw DetectorError("the model's answer holds no JSON list of boxes: " +
                            shortQuote(answer));
    json j = json::parse(t.substr(first), nullptr, false);
    if (j.is_discarded()) {
        const auto last = t.find_last_of("]}");
        if (last != std::string::npos && last > first)
            j = json::parse(t.substr(first, last - first + 1), nullptr, false);
    }
    if (j.is_discarded())
        throw DetectorError("the model's answer is not JSON: " + shortQuote(answer));
    if (j.is_object()) {
        // {"objects": [...]} or one box on its own.
        const json* list = nullptr;
        for (const char* key : {"objects", "boxes", "detections", "results"}) {
            if (j.contains(key) && j[key].is_array())
                list = &j[key];
        }
        j = list ? *list : json::array({j});
    }
    if (!j.is_array())
        throw DetectorError("the model's answer is not a list of boxes: " + shortQuote(answer));
    const double sx = format == GroundingFormat::Normalised1000
                          ? frame.width / 1000.0
                          : frame.width / static_cast<double>(std::max(1, modelInput.width));
    const double sy = format == GroundingFormat::Normalised1000
                          ? frame.height / 1000.0
                          : frame.height / static_cast<double>(std::max(1, modelInput.height));
    std::vector<RawInstance> out;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string where = "box " + std::to_string(i);
        const json& b = j[i];
        if (!b.is_object())
            throw DetectorError(where + " of the model's answer is not an object");
        const char* key = b.contains("bbox_2d") ? "bbox_2d" : "bbox";
        if (!b.contains(key))
            throw DetectorError(where + " of the model's answer has no bbox_2d");
        const auto c = corners(b[key], where + ".bbox_2d");
        RawInstance r;
        r.label = b.contains("label") ? text(b, "label", where) : std::string();
        r.score = b.contains("score") && b["score"].is_number() ? b["score"].get<double>() : 1.0;
        r.x0 = c[0] * sx, r.y0 = c[1] * sy, r.x1 = c[2] * sx, r.y1 = c[3] * sy;
        out.push_back(std::move(r));
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// The clients

NetworkDetector::NetworkDetector(DetectorSettings settings)
    : m_settings(std::move(settings)) {
    m_prompt = detectorPrompt("", KnowledgeBase::builtIn(), m_settings.maxPhrases);
}

void NetworkDetector::setGoal(const std::string& goal) {
    m_prompt = detectorPrompt(goal, KnowledgeBase::builtIn(), m_settings.maxPhrases);
}

DetectorExchange NetworkDetector::lastExchange() const {
    std::lock_guard lock(m_mutex);
    return m_last;
}

std::optional<DetectorDiagnostics> NetworkDetector::diagnostics() const {
    const DetectorExchange e = lastExchange();
    DetectorDiagnostics d;
    d.description = description();
    d.asked = !e.server.empty();
    d.server = e.server;
    d.prompt = e.prompt;
    d.answer = e.answer.substr(0, 2000);
    d.instances = e.detections.size();
    d.seconds = e.seconds;
    d.notes = e.report.notes;
    return d;
}

std::string NetworkDetector::post(const std::string& url, const std::string& body,
                                  std::vector<std::string> headers) const {
    http::Request request;
    request.url = url;
    request.body = body;
    request.headers = std::move(headers);
    request.connectTimeoutSeconds = m_settings.connectTimeoutSeconds;
    request.timeoutSeconds = m_settings.timeoutSeconds;
    request.maxBodyBytes = std::size_t{256} << 20; // masks of a full frame, many objects
    request.cancel = m_cancel.load();
    request.unreachableHint = "check the detector's URL and that its server runs";
    std::string shown = url;
    if (const auto q = shown.find("api_key="); q != std::string::npos)
        shown = shown.substr(0, q) + "api_key=***";
    http::Reply reply;
    try {
        reply = http::post(request, shown);
    } catch (const http::HttpError& e) {
        throw DetectorError(std::string("the detector: ") + e.what());
    }
    if (reply.status < 200 || reply.status >= 300) {
        throw DetectorError("the detector at " + shown + " answered HTTP " +
                            std::to_string(reply.status) + ": " + shortQuote(reply.body));
    }
    return std::move(reply.body);
}

std::vector<Detection> NetworkDetector::detect(const Frame& frame) {
    if (frame.rgb.empty() || frame.rgb.type() != CV_8UC3)
        throw DetectorError("the detector needs a colour image; the camera gave none");
    DetectorExchange exchange;
    exchange.server = description();
    exchange.prompt = m_prompt.text();
    exchange.imageSent = frame.rgb;
    exchange.frameSequence = frame.sequence;
    const auto started = std::chrono::steady_clock::now();
    std::vector<RawInstance> raw;
    try {
        raw = ask(frame, exchange);
        exchange.detections = checkedDetections(std::move(raw), frame, m_prompt, m_settings.limits,
                                                description(), &exchange.report);
    } catch (const DetectorError& e) {
        exchange.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        exchange.report.notes.push_back(std::string("failed: ") + e.what());
        {
            std::lock_guard lock(m_mutex);
            m_last = exchange;
        }
        throw;
    }
    exchange.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    for (const std::string& n : exchange.report.notes)
        qCInfo(lcDetect, "%s: %s", exchange.server.c_str(), n.c_str());
    std::vector<Detection> out = exchange.detections;
    std::lock_guard lock(m_mutex);
    m_last = std::move(exchange);
    return out;
}

GroundedSamDetector::GroundedSamDetector(DetectorSettings settings)
    : NetworkDetector(std::move(settings)) {}

std::string GroundedSamDetector::description() const {
    return "GroundedSAM2 server at " + m_settings.url;
}

std::vector<RawInstance> GroundedSamDetector::ask(const Frame& frame, DetectorExchange& exchange) {
    const json request = {{"image", pngBase64(frame.rgb)},
                          {"text_prompt", m_prompt.text()},
                          {"box_threshold", m_settings.limits.boxThreshold},
                          {"text_threshold", m_settings.limits.textThreshold}};
    std::vector<std::string> headers;
    if (!m_settings.apiKey.empty())
        headers.push_back("Authorization: Bearer " + m_settings.apiKey);
    exchange.answer = post(m_settings.url, request.dump(), headers);
    try {
        return parseGroundedSamAnswer(exchange.answer, frame.rgb.size());
    } catch (const DetectorError& e) {
        throw DetectorError(description() + ": " + e.what());
    }
}

RoboflowDetector::RoboflowDetector(DetectorSettings settings)
    : NetworkDetector(std::move(settings)) {}

std::string RoboflowDetector::description() const {
    return std::string("Roboflow Inference (") +
           (m_settings.kind == "roboflow-yolo-world" ? "YOLO-World" : "Grounding DINO") +
           (m_settings.sam2Masks ? " + SAM 2" : "") + ") at " + m_settings.url;
}

std::vector<RawInstance> RoboflowDetector::ask(const Frame& frame, DetectorExchange& exchange) {
    std::string base = m_settings.url;
    while (!base.empty() && base.back() == '/')
        base.pop_back();
    const std::string key =
        m_settings.apiKey.empty() ? std::string() : "?api_key=" + m_settings.apiKey;
    const json image = {{"type", "base64"}, {"value", pngBase64(frame.rgb)}};
    const bool yolo = m_settings.kind == "roboflow-yolo-world";
    json request = {{"image", image}, {"text", m_prompt.phrases}};
    if (yolo) {
        request["confidence"] = m_settings.limits.boxThreshold;
    } else {
        request["box_threshold"] = m_settings.limits.boxThreshold;
        request["text_threshold"] = m_settings.limits.textThreshold;
        request["class_agnostic_nms"] = false; // done here, with the labels' scores
    }
    exchange.answer =
        post(base + (yolo ? "/yolo_world/infer" : "/grounding_dino/infer") + key, request.dump());
    std::vector<RawInstance> raw;
    try {
        raw = parseRoboflowBoxes(exchange.answer);
    } catch (const DetectorError& e) {
        throw DetectorError(description() + ": " + e.what());
    }
    if (!m_settings.sam2Masks)
        return raw;
    for (RawInstance& r : raw) {
        if (r.score < m_settings.limits.boxThreshold || m_prompt.phraseFor(r.label).empty())
            continue; // dropped by the checks anyway: no mask asked for
        const json box = {{"x", (r.x0 + r.x1) / 2},
                          {"y", (r.y0 + r.y1) / 2},
                          {"width", r.x1 - r.x0},
                          {"height", r.y1 - r.y0}};
        const json sam = {{"image", image},
                          {"prompts", {{"prompts", json::array({{{"box", box}}})}}},
                          {"multimask_output", false},
                          {"format", "json"}};
        const std::string answer = post(base + "/sam2/segment_image" + key, sam.dump());
        try {
            r.mask = parseRoboflowSam2(answer, frame.rgb.size());
        } catch (const DetectorError& e) {
            throw DetectorError(description() + " (SAM 2 for '" + r.label + "'): " + e.what());
        }
        if (!r.mask.empty() && cv::countNonZero(r.mask) == 0)
            r.mask.release(); // no polygon: the box and depth make the mask
    }
    return raw;
}

VlmGroundingDetector::VlmGroundingDetector(DetectorSettings settings,
                                           std::unique_ptr<vlm::ChatBackend> chat)
    : NetworkDetector(std::move(settings))
    , m_chat(std::move(chat)) {}

VlmGroundingDetector::~VlmGroundingDetector() = default;

std::string VlmGroundingDetector::description() const {
    return "VLM grounding (" + m_settings.model + ", " + nameOf(m_settings.grounding) +
           " boxes) at " + m_settings.url;
}

std::vector<RawInstance> VlmGroundingDetector::ask(const Frame& frame, DetectorExchange& exchange) {
    vlm::PromptLibrary prompts(vlm::builtInPromptDir());
    std::string phrases;
    for (const std::string& p : m_prompt.phrases)
        phrases += (phrases.empty() ? "" : ", ") + p;
    const cv::Size modelInput = qwenResize(frame.rgb.size());
    const std::string coordinates = m_settings.grounding == GroundingFormat::Normalised1000
                                        ? "coordinates from 0 to 1000 on both axes"
                                        : "absolute pixel coordinates of the image (" +
                                              std::to_string(modelInput.width) + "x" +
                                              std::to_string(modelInput.height) + ")";
    vlm::ChatRequest request;
    try {
        const vlm::PromptTemplate t = prompts.get("grounding");
        request.messages.push_back(
            {"user",
             vlm::PromptLibrary::render(t.text,
                                        {{"phrases", phrases}, {"coordinates", coordinates}}),
             {vlm::pngPart(frame.rgb, "high")}});
    } catch (const std::exception& e) {
        throw DetectorError(std::string("the grounding prompt: ") + e.what());
    }
    request.maxTokens = 4096;
    try {
        const vlm::ChatResponse response = m_chat->complete(request, m_cancel.load());
        exchange.answer = response.content;
    } catch (const vlm::ChatError& e) {
        throw DetectorError(description() + ": " + m_chat->scrub(e.what()));
    }
    try {
        return parseGroundingAnswer(exchange.answer, m_settings.grounding, frame.rgb.size(),
                                    modelInput);
    } catch (const DetectorError& e) {
        throw DetectorError(description() + ": " + e.what());
    }
}

std::unique_ptr<NetworkDetector> makeNetworkDetector(const DetectorSettings& s) {
    if (const std::string problem = http::urlProblem(s.url, "the detector URL"); !problem.empty())
        throw DetectorError(problem);
    if (s.kind == "groundedsam2")
        return std::make_unique<GroundedSamDetector>(s);
    if (s.kind == "roboflow" || s.kind == "roboflow-yolo-world")
        return std::make_unique<RoboflowDetector>(s);
    if (s.kind == "vlm") {
        if (s.model.empty())
            throw DetectorError("VLM grounding needs the model's name (--detector-model)");
        vlm::EndpointConfig endpoint = vlm::EndpointConfig::forKind(vlm::ServerKind::VLLM);
        endpoint.baseUrl = s.url;
        endpoint.model = s.model;
        endpoint.apiKey = s.apiKey;
        endpoint.connectTimeoutSeconds = s.connectTimeoutSeconds;
        endpoint.totalTimeoutSeconds = s.timeoutSeconds;
        endpoint.callDeadlineSeconds = s.timeoutSeconds * 2;
        endpoint.maxAttempts = 2;
        return std::make_unique<VlmGroundingDetector>(s,
                                                      std::make_unique<vlm::ChatClient>(endpoint));
    }
    throw DetectorError("detector '" + s.kind +
                        "' is not a kind this build asks; use groundedsam2, roboflow, "
                        "roboflow-yolo-world or vlm");
}

} // namespace evlm::detect
