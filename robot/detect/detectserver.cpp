#include "robot/detect/detectserver.h"

#include "engine/utf8.h"
#include "robot/detect/detections.h"
#include "robot/ur/tcp.h"

#include <QByteArray>
#include <QLoggingCategory>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>

Q_LOGGING_CATEGORY(lcDetectServer, "evlm.robot.detectserver", QtInfoMsg)

namespace evlm::detect {

using namespace std::chrono_literals;

namespace {

constexpr std::size_t kMaxBody = std::size_t{64} << 20;

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t\r\n");
    if (a == std::string::npos)
        return {};
    const auto b = s.find_last_not_of(" \t\r\n");
    return s.substr(a, b - a + 1);
}

std::string lower(std::string s) {
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string httpAnswer(int status, const std::string& body) {
    const char* reason = status == 200   ? "OK"
                         : status == 400 ? "Bad Request"
                         : status == 404 ? "Not Found"
                         : status == 405 ? "Method Not Allowed"
                         : status == 409 ? "Conflict"
                         : status == 413 ? "Payload Too Large"
                                         : "Internal Server Error";
    return "HTTP/1.1 " + std::to_string(status) + " " + reason +
           "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
           "\r\nConnection: close\r\n\r\n" + body;
}

std::string errorBody(const std::string& message) {
    return nlohmann::json{{"error", validUtf8(message)}}.dump();
}

} // namespace

DetectRequest parseDetectRequest(const std::string& body) {
    const nlohmann::json j = nlohmann::json::parse(body, nullptr, false);
    if (j.is_discarded() || !j.is_object())
        throw BadRequest("the request is not a JSON object");
    DetectRequest r;
    const auto image = j.find("image");
    if (image == j.end() || !image->is_string())
        throw BadRequest("the request has no 'image' (a base64 PNG or JPEG)");
    const QByteArray::FromBase64Result decoded =
        QByteArray::fromBase64Encoding(QByteArray::fromStdString(image->get<std::string>()),
                                       QByteArray::AbortOnBase64DecodingErrors);
    if (!decoded)
        throw BadRequest("'image' is not base64");
    const cv::Mat bytes(1, static_cast<int>(decoded.decoded.size()), CV_8UC1,
                        const_cast<char*>(decoded.decoded.data()));
    cv::Mat bgr;
    try {
        bgr = decoded.decoded.isEmpty() ? cv::Mat() : cv::imdecode(bytes, cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {
        bgr.release();
    }
    if (bgr.empty())
        throw BadRequest("'image' is no PNG or JPEG this server can read");
    cv::cvtColor(bgr, r.rgb, cv::COLOR_BGR2RGB);
    const auto prompt = j.find("text_prompt");
    if (prompt == j.end() || !prompt->is_string())
        throw BadRequest("the request has no 'text_prompt' (phrases ending in dots)");
    r.textPrompt = validUtf8(prompt->get<std::string>());
    std::string part;
    for (char c : r.textPrompt + ".") {
        if (c == '.') {
            if (const std::string p = lower(trim(part)); !p.empty())
                r.phrases.push_back(p);
            part.clear();
        } else {
            part += c;
        }
    }
    if (r.phrases.empty())
        throw BadRequest("'text_prompt' names nothing to find");
    for (const char* key : {"box_threshold", "text_threshold"}) {
        const auto it = j.find(key);
        if (it == j.end())
            continue;
        if (!it->is_number() || it->get<double>() < 0 || it->get<double>() > 1)
            throw BadRequest(std::string("'") + key + "' must be a number from 0 to 1");
        (std::string(key) == "box_threshold" ? r.boxThreshold : r.textThreshold) =
            it->get<double>();
    }
    return r;
}

std::string detectAnswer(const std::vector<Detection>& detections, cv::Size size) {
    nlohmann::json list = nlohmann::json::array();
    for (const Detection& d : detections) {
        list.push_back({{"class_name", d.label},
                        {"bbox", {d.box.x, d.box.y, d.box.x + d.box.width, d.box.y + d.box.height}},
                        {"score", d.score},
                        {"segmentation", encodeCocoRle(d.mask)}});
    }
    return nlohmann::json{{"annotations", list},
                          {"box_format", "xyxy"},
                          {"img_width", size.width},
                          {"img_height", size.height}}
        .dump();
}

struct DetectServer::Impl {
    Source source;
    ur::TcpListener listener;
    std::atomic<bool> quit{false};
    std::string host;
    std::thread thread;

    void serve(ur::TcpSocket& socket, std::atomic<int>& served) {
        std::string in;
        std::size_t headerEnd = std::string::npos;
        const auto deadline = std::chrono::steady_clock::now() + 30s;
        while ((headerEnd = in.find("\r\n\r\n")) == std::string::npos) {
            if (in.size() > 64 * 1024 || std::chrono::steady_clock::now() > deadline)
                return;
            in += socket.receiveSome(200ms);
        }
        const std::string head = in.substr(0, headerEnd);
        std::string body = in.substr(headerEnd + 4);
        const std::string requestLine = head.substr(0, head.find("\r\n"));
        std::size_t length = 0;
        std::size_t at = 0;
        while ((at = head.find("\r\n", at)) != std::string::npos) {
            at += 2;
            const std::string line = head.substr(at, head.find("\r\n", at) - at);
            const auto colon = line.find(':');
            if (colon != std::string::npos && lower(line.substr(0, colon)) == "content-length") {
                try {
                    length = std::stoull(trim(line.substr(colon + 1)));
                } catch (const std::exception&) {
                    socket.sendAll(httpAnswer(400, errorBody("Content-Length is no number")));
                    return;
                }
            }
        }
        if (length > kMaxBody) {
            socket.sendAll(httpAnswer(413, errorBody("the request is larger than 64 MB")));
            return;
        }
        while (body.size() < length) {
            if (std::chrono::steady_clock::now() > deadline)
                return;
            body += socket.receiveSome(200ms);
        }
        body.resize(length);
        const auto sp1 = requestLine.find(' ');
        const auto sp2 = requestLine.find(' ', sp1 + 1);
        const std::string method = requestLine.substr(0, sp1);
        const std::string path =
            sp1 == std::string::npos ? std::string() : requestLine.substr(sp1 + 1, sp2 - sp1 - 1);
        if (path != "/detect" && path != "/") {
            socket.sendAll(httpAnswer(404, errorBody("POST /detect is the one thing served here")));
            return;
        }
        if (method != "POST") {
            socket.sendAll(httpAnswer(405, errorBody("POST /detect with a JSON body")));
            return;
        }
        int status = 200;
        std::string answer;
        try {
            const DetectRequest request = parseDetectRequest(body);
            answer = detectAnswer(source(request), request.rgb.size());
            ++served;
        } catch (const BadRequest& e) {
            status = 400;
            answer = errorBody(e.what());
        } catch (const std::exception& e) {
            status = 409;
            answer = errorBody(e.what());
        }
        if (status != 200)
            qCWarning(lcDetectServer, "answered %d: %s", status, answer.c_str());
        socket.sendAll(httpAnswer(status, answer));
    }
};

DetectServer::DetectServer(Source source, const std::string& host, int port)
    : m_impl(std::make_unique<Impl>()) {
    m_impl->source = std::move(source);
    m_impl->host = host;
    try {
        m_impl->listener = ur::TcpListener::listen(host, port);
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string("the detection server cannot listen: ") + e.what());
    }
    m_impl->thread = std::thread([this] {
        while (!m_impl->quit) {
            std::optional<ur::TcpSocket> socket = m_impl->listener.accept(50ms);
            if (!socket)
                continue;
            try {
                m_impl->serve(*socket, m_served);
            } catch (const std::exception& e) {
                qCInfo(lcDetectServer, "a client left: %s", e.what());
            }
        }
    });
}

DetectServer::~DetectServer() {
    m_impl->quit = true;
    m_impl->listener.shutdown();
    m_impl->thread.join();
}

int DetectServer::port() const {
    return m_impl->listener.port();
}

std::string DetectServer::url() const {
    return "http://" + m_impl->host + ":" + std::to_string(port()) + "/detect";
}

} // namespace evlm::detect
