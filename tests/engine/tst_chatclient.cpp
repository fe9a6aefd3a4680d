// The libcurl chat client against a real HTTP server on 127.0.0.1 that checks each request and
// answers from a script.

#include "engine/vlm/chatclient.h"
#include "tests/httpserver.h"

#include <QElapsedTimer>
#include <QTest>

#include <cstdint>
#include <thread>

using namespace evlm::vlm;
using evlm::test::HttpResponse;
using evlm::test::HttpServer;

namespace {

const char* kKey = "sk-test-SECRET-1234567890";

/// A gzip member holding `data` in stored (uncompressed) deflate blocks, as a server that
/// compresses unasked might send it.
std::string gzipStored(const std::string& data) {
    auto crc32 = [](const std::string& d) {
        std::uint32_t c = 0xFFFFFFFFu;
        for (unsigned char b : d) {
            c ^= b;
            for (int k = 0; k < 8; ++k) {
                c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
            }
        }
        return c ^ 0xFFFFFFFFu;
    };
    std::string out("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\xff", 10);
    std::size_t at = 0;
    do {
        const std::size_t n = std::min<std::size_t>(65535, data.size() - at);
        const bool last = at + n == data.size();
        out += static_cast<char>(last ? 1 : 0);
        out += static_cast<char>(n & 0xFF);
        out += static_cast<char>(n >> 8);
        out += static_cast<char>(~n & 0xFF);
        out += static_cast<char>((~n >> 8) & 0xFF);
        out += data.substr(at, n);
        at += n;
    } while (at < data.size());
    for (std::uint32_t v : {crc32(data), static_cast<std::uint32_t>(data.size())}) {
        for (int k = 0; k < 4; ++k) {
            out += static_cast<char>((v >> (8 * k)) & 0xFF);
        }
    }
    return out;
}

std::string completion(const std::string& content, int prompt = 120, int completionTokens = 30) {
    return nlohmann::json{
        {"id", "chatcmpl-1"},
        {"model", "gpt-4o-2024-08-06"},
        {"system_fingerprint", "fp_test"},
        {"choices",
         {{{"index", 0},
           {"message", {{"role", "assistant"}, {"content", content}, {"refusal", nullptr}}},
           {"finish_reason", "stop"}}}},
        {"usage",
         {{"prompt_tokens", prompt},
          {"completion_tokens", completionTokens},
          {"total_tokens", prompt + completionTokens},
          {"prompt_tokens_details", {{"cached_tokens", 64}}}}}}
        .dump();
}

EndpointConfig config(const HttpServer& server) {
    EndpointConfig c = EndpointConfig::forKind(ServerKind::OpenAI);
    c.baseUrl = server.baseUrl();
    c.apiKey = kKey;
    c.backoffBaseSeconds = 0.05;
    c.totalTimeoutSeconds = 5;
    return c;
}

ChatRequest request() {
    ChatRequest r;
    r.messages = {{"system", "You are the validator.", {}},
                  {"user", "Did the step succeed?", {{"image/png", "iVBORw0KGgo=", "low"}}}};
    r.schema = {{"type", "object"},
                {"properties", {{"verdict", {{"type", "string"}, {"enum", {"yes", "no"}}}}}},
                {"required", {"verdict"}},
                {"additionalProperties", false}};
    r.schemaName = "feedback";
    r.seed = 7;
    r.maxTokens = 300;
    return r;
}

} // namespace

class TestChatClient : public QObject {
    Q_OBJECT

private slots:
    void requestShapeAndAnswer();
    void serverVariants();
    void retriesHonourRetryAfter();
    void retriesServerErrorsThenGivesUp();
    void noRetryOnClientErrorsOrQuota();
    void timeout();
    void droppedConnection();
    void cancelMidRequest();
    void unreachableEndpoint();
    void repliesOfTheWrongShapeNeverThrowPastTheClient_data();
    void repliesOfTheWrongShapeNeverThrowPastTheClient();
    void anUnaskedGzipBodyIsDecoded();
    void onlyHttpAndHttps();
    void aLongRetryAfterEndsTheCallAtOnce();
    void aSlowServerMeetsTheCallsDeadline();
    void theKeyIsScrubbedFromEchoes();
};

void TestChatClient::requestShapeAndAnswer() {
    HttpServer server;
    server.push({200, completion(R"({"verdict": "yes"})"), {}, 0, false});
    ChatClient client(config(server));
    const ChatResponse r = client.complete(request());
    QCOMPARE(r.content, std::string(R"({"verdict": "yes"})"));
    QCOMPARE(r.usage.prompt, 120);
    QCOMPARE(r.usage.completion, 30);
    QCOMPARE(r.usage.total, 150);
    QCOMPARE(r.usage.cached, 64);
    QCOMPARE(r.systemFingerprint, std::string("fp_test"));
    QCOMPARE(r.attempts, 1);

    const auto requests = server.requests();
    QCOMPARE(requests.size(), std::size_t(1));
    const auto& q = requests[0];
    QCOMPARE(q.method, std::string("POST"));
    QCOMPARE(q.path, std::string("/v1/chat/completions"));
    QCOMPARE(q.headers.at("authorization"), std::string("Bearer ") + kKey);
    QCOMPARE(q.headers.at("content-type"), std::string("application/json"));
    const auto body = nlohmann::json::parse(q.body);
    QCOMPARE(body["model"].get<std::string>(), std::string("gpt-4o"));
    QCOMPARE(body["seed"].get<int>(), 7);
    QCOMPARE(body["max_completion_tokens"].get<int>(), 300);
    QVERIFY(!body.contains("max_tokens"));
    QCOMPARE(body["temperature"].get<double>(), 0.0);
    const auto& image = body["messages"][1]["content"][1];
    QCOMPARE(image["type"].get<std::string>(), std::string("image_url"));
    QCOMPARE(image["image_url"]["url"].get<std::string>(),
             std::string("data:image/png;base64,iVBORw0KGgo="));
    QCOMPARE(image["image_url"]["detail"].get<std::string>(), std::string("low"));
    const auto& format = body["response_format"];
    QCOMPARE(format["type"].get<std::string>(), std::string("json_schema"));
    QCOMPARE(format["json_schema"]["name"].get<std::string>(), std::string("feedback"));
    QVERIFY(format["json_schema"]["strict"].get<bool>());
    QVERIFY(format["json_schema"]["schema"] == request().schema);
}

void TestChatClient::serverVariants() {
    HttpServer server;
    for (int i = 0; i < 2; ++i) {
        server.push({200, completion("{}"), {}, 0, false});
    }
    EndpointConfig llama = EndpointConfig::forKind(ServerKind::LlamaCpp);
    llama.baseUrl = server.baseUrl();
    ChatClient(llama).complete(request());
    EndpointConfig azure = EndpointConfig::forKind(ServerKind::Azure);
    azure.baseUrl = "http://127.0.0.1:" + std::to_string(server.port());
    azure.model = "my-gpt4o";
    azure.apiKey = kKey;
    ChatClient(azure).complete(request());
    const auto requests = server.requests();
    const auto l = nlohmann::json::parse(requests[0].body);
    QVERIFY(l["response_format"]["schema"] == request().schema); // llama.cpp: schema at the top
    QVERIFY(l.contains("max_tokens") && !requests[0].headers.count("authorization"));
    QCOMPARE(requests[1].path,
             std::string("/openai/deployments/my-gpt4o/chat/completions?api-version=2024-10-21"));
    QCOMPARE(requests[1].headers.at("api-key"), std::string(kKey));
    QVERIFY(!nlohmann::json::parse(requests[1].body).contains("model"));
}

void TestChatClient::retriesHonourRetryAfter() {
    HttpServer server;
    server.push({429,
                 R"({"error": {"message": "Rate limit reached", "code": "rate_limit_exceeded"}})",
                 {{"Retry-After", "1"}},
                 0,
                 false});
    server.push({200, completion("{}"), {}, 0, false});
    ChatClient client(config(server));
    QElapsedTimer t;
    t.start();
    const ChatResponse r = client.complete(request());
    QCOMPARE(r.attempts, 2);
    QVERIFY2(t.elapsed() >= 950, qPrintable(QString::number(t.elapsed())));
    // retry-after-ms takes precedence.
    server.push({429,
                 R"({"error": {"message": "slow down"}})",
                 {{"retry-after-ms", "200"}, {"Retry-After", "30"}},
                 0,
                 false});
    server.push({200, completion("{}"), {}, 0, false});
    t.restart();
    QCOMPARE(client.complete(request()).attempts, 2);
    QVERIFY2(t.elapsed() >= 190 && t.elapsed() < 5000, qPrintable(QString::number(t.elapsed())));
}

void TestChatClient::retriesServerErrorsThenGivesUp() {
    HttpServer server;
    server.push({500, R"({"error": {"message": "The server had an error"}})", {}, 0, false});
    server.push({503, "overloaded", {}, 0, false});
    server.push({200, completion("{}"), {}, 0, false});
    ChatClient client(config(server));
    QCOMPARE(client.complete(request()).attempts, 3);
    for (int i = 0; i < 4; ++i) {
        server.push({502, R"({"error": {"message": "Bad gateway"}})", {}, 0, false});
    }
    try {
        client.complete(request());
        QFAIL("four 502s did not fail");
    } catch (const ChatError& e) {
        QCOMPARE(e.kind(), ChatError::Kind::Http);
        QCOMPARE(e.status(), 502);
        QVERIFY2(QString::fromUtf8(e.what()).contains("HTTP 502: Bad gateway (after 4 attempts)"),
                 e.what());
    }
    QCOMPARE(server.requests().size(), std::size_t(7));
}

void TestChatClient::noRetryOnClientErrorsOrQuota() {
    HttpServer server;
    server.push(
        {401,
         std::string(R"({"error": {"message": "Incorrect API key provided: )") + kKey + R"("}})",
         {},
         0,
         false});
    ChatClient client(config(server));
    try {
        client.complete(request());
        QFAIL("a 401 was accepted");
    } catch (const ChatError& e) {
        QCOMPARE(e.status(), 401);
        QVERIFY(!e.retryable());
        QVERIFY2(!QString::fromUtf8(e.what()).contains(kKey), e.what()); // the key never shows
        QVERIFY(QString::fromUtf8(e.what()).contains("Incorrect API key provided: ***"));
    }
    server.push(
        {429,
         R"({"error": {"message": "You exceeded your current quota", "code": "insufficient_quota"}})",
         {{"Retry-After", "1"}},
         0,
         false});
    try {
        client.complete(request());
        QFAIL("insufficient_quota was accepted");
    } catch (const ChatError& e) {
        QCOMPARE(e.kind(), ChatError::Kind::Quota);
        QVERIFY(QString::fromUtf8(e.what()).contains("not retried"));
    }
    QCOMPARE(server.requests().size(), std::size_t(2)); // one each: no retries
}

void TestChatClient::timeout() {
    HttpServer server;
    server.push({200, completion("{}"), {}, 3000, false});
    EndpointConfig c = config(server);
    c.totalTimeoutSeconds = 0.5;
    c.maxAttempts = 1;
    ChatClient client(c);
    QElapsedTimer t;
    t.start();
    try {
        client.complete(request());
        QFAIL("a slow answer did not time out");
    } catch (const ChatError& e) {
        QCOMPARE(e.kind(), ChatError::Kind::Timeout);
        QVERIFY(QString::fromUtf8(e.what()).contains("did not answer within"));
    }
    QVERIFY(t.elapsed() < 2000);
}

void TestChatClient::droppedConnection() {
    HttpServer server;
    server.push({200, "", {}, 0, true});
    server.push({200, completion("{}"), {}, 0, false});
    ChatClient client(config(server));
    QCOMPARE(client.complete(request()).attempts, 2); // a network error is retried
}

void TestChatClient::cancelMidRequest() {
    HttpServer server;
    server.push({200, completion("{}"), {}, 4000, false});
    ChatClient client(config(server));
    std::atomic<bool> cancel{false};
    QElapsedTimer t;
    std::thread canceller([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        t.start();
        cancel = true;
    });
    try {
        client.complete(request(), &cancel);
        QFAIL("a cancelled request returned");
    } catch (const ChatError& e) {
        QCOMPARE(e.kind(), ChatError::Kind::Cancelled);
    }
    const qint64 ms = t.elapsed();
    canceller.join();
    qInfo("cancelled %lld ms after the flag was set", static_cast<long long>(ms));
}

void TestChatClient::unreachableEndpoint() {
    EndpointConfig c = EndpointConfig::forKind(ServerKind::VLLM);
    c.baseUrl = "http://127.0.0.1:9/v1"; // nothing listens on the discard port
    c.maxAttempts = 2;
    c.backoffBaseSeconds = 0.01;
    try {
        ChatClient(c).complete(request());
        QFAIL("an unreachable endpoint answered");
    } catch (const ChatError& e) {
        QCOMPARE(e.kind(), ChatError::Kind::Network);
        QVERIFY2(QString::fromUtf8(e.what()).contains(
                     "cannot reach http://127.0.0.1:9/v1/chat/completions"),
                 e.what());
        QVERIFY(QString::fromUtf8(e.what()).contains("check the base URL"));
    }
}

void TestChatClient::repliesOfTheWrongShapeNeverThrowPastTheClient_data() {
    QTest::addColumn<int>("status");
    QTest::addColumn<QByteArray>("body");
    QTest::addColumn<QString>("expected"); // in the content, or in the ChatError's message
    const QByteArray ok = QByteArray::fromStdString(completion(R"({"verdict": "yes"})"));
    QTest::newRow("model is a number")
        << 200 << QByteArray(R"({"model": 4, "choices": [{"message": {"content": "{}"}}]})")
        << "{}";
    QTest::newRow("token counts are strings")
        << 200
        << QByteArray(R"({"choices": [{"message": {"content": "x"}}], "usage": {"prompt_tokens":
                      "12", "completion_tokens": [], "total_tokens": 1e999}})")
        << "x";
    QTest::newRow("error message is a number")
        << 500 << QByteArray(R"({"error": {"message": 42, "code": 7}})") << "HTTP 500: 42";
    QTest::newRow("error is a string")
        << 400 << QByteArray(R"({"error": "bad"})") << "HTTP 400: bad";
    QTest::newRow("not UTF-8")
        << 200 << QByteArray("{\"choices\": [{\"message\": {\"content\": \"ja\xff\xfe\"}}]}")
        << "ja\uFFFD\uFFFD";
    QTest::newRow("choices not objects")
        << 200 << QByteArray(R"({"choices": [7]})") << "not a chat completion";
    QTest::newRow("message not an object")
        << 200 << QByteArray(R"({"choices": [{"message": "hi"}]})") << "not a chat completion";
    QTest::newRow("number beyond a double")
        << 200 << QByteArray("[1e999]") << "not a chat completion";
    QTest::newRow("top level array") << 200 << QByteArray("[]") << "not a chat completion";
    QTest::newRow("body not UTF-8 in an error")
        << 503 << QByteArray("\xff\xfe\xfd gateway") << "HTTP 503";
    (void)ok;
}

void TestChatClient::repliesOfTheWrongShapeNeverThrowPastTheClient() {
    QFETCH(int, status);
    QFETCH(QByteArray, body);
    QFETCH(QString, expected);
    try {
        const ChatResponse r = parseCompletion(status, body.toStdString(), "http://x/v1", kKey);
        QVERIFY2(nlohmann::json(r.content).dump().size() > 0, "content must be valid UTF-8");
        QVERIFY2(QString::fromStdString(r.content).contains(expected), r.content.c_str());
        QVERIFY(r.usage.prompt >= 0 && r.usage.completion >= 0);
    } catch (const ChatError& e) {
        QVERIFY2(!expected.isEmpty() && QString::fromUtf8(e.what()).contains(expected), e.what());
        QVERIFY(nlohmann::json(std::string(e.what())).dump().size() > 0); // valid UTF-8
    }
}

void TestChatClient::anUnaskedGzipBodyIsDecoded() {
    HttpServer server;
    server.push({200,
                 gzipStored(completion(R"({"verdict": "yes"})")),
                 {{"Content-Encoding", "gzip"}},
                 0,
                 false});
    ChatClient client(config(server));
    const ChatResponse r = client.complete(request());
    QCOMPARE(r.content, std::string(R"({"verdict": "yes"})"));
    server.push({200, "not really brotli", {{"Content-Encoding", "br-unknown"}}, 0, false});
    try {
        client.complete(request());
        QFAIL("an undecodable body was accepted");
    } catch (const ChatError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("content encoding"), e.what());
    }
}

void TestChatClient::onlyHttpAndHttps() {
    // Issue 11: --vlm-url 'file:///etc/passwd?' read a local file and printed its first line.
    for (const char* url :
         {"file:///etc/passwd?", "ftp://127.0.0.1/v1", "gopher://x", "/etc", "http://"}) {
        EndpointConfig c = EndpointConfig::forKind(ServerKind::VLLM);
        c.baseUrl = url;
        ChatClient client(c);
        try {
            client.complete(request());
            QFAIL(url);
        } catch (const ChatError& e) {
            const QString what = QString::fromUtf8(e.what());
            QVERIFY2(what.contains("http://") || what.contains("names no host"), e.what());
            QVERIFY2(!what.contains("root:"), e.what());
        }
        QVERIFY(!baseUrlProblem(url).empty());
    }
    QVERIFY(baseUrlProblem("http://127.0.0.1:8000/v1").empty());
    QVERIFY(baseUrlProblem("HTTPS://api.openai.com/v1").empty());
}

void TestChatClient::aLongRetryAfterEndsTheCallAtOnce() {
    // A 429 with Retry-After: 60 blocked a call for 186 s. A wait longer than the cap ends
    // the call at once, saying how long the server asked for.
    HttpServer server;
    server.push({429, R"({"error": {"message": "slow down"}})", {{"Retry-After", "60"}}, 0, false});
    EndpointConfig c = config(server);
    c.maxRetryAfterSeconds = 5;
    ChatClient client(c);
    QElapsedTimer t;
    t.start();
    try {
        client.complete(request());
        QFAIL("the call waited for a long Retry-After");
    } catch (const ChatError& e) {
        QVERIFY2(QString::fromUtf8(e.what()).contains("asks to wait 60 s"), e.what());
    }
    QVERIFY2(t.elapsed() < 4000, qPrintable(QString::number(t.elapsed())));
    QCOMPARE(server.requests().size(), std::size_t(1));
}

void TestChatClient::aSlowServerMeetsTheCallsDeadline() {
    // A slow or dripping server held one call for 489 s (4 tries x 120 s). The call's own
    // deadline bounds every try and every wait together.
    HttpServer server;
    server.setResponder([](const evlm::test::HttpRequest&) {
        return HttpResponse{200, completion("late"), {}, 20000, false};
    });
    EndpointConfig c = config(server);
    c.totalTimeoutSeconds = 60;
    c.callDeadlineSeconds = 1.5;
    ChatClient client(c);
    QElapsedTimer t;
    t.start();
    try {
        client.complete(request());
        QFAIL("a late answer was waited for");
    } catch (const ChatError& e) {
        QCOMPARE(e.kind(), ChatError::Kind::Timeout);
        QVERIFY2(QString::fromUtf8(e.what()).contains("deadline"), e.what());
    }
    QVERIFY2(t.elapsed() < 10000, qPrintable(QString::number(t.elapsed()))); // not 4 x 20 s
}

void TestChatClient::theKeyIsScrubbedFromEchoes() {
    HttpServer server;
    ChatClient client(config(server));
    QCOMPARE(client.scrub(std::string("key=") + kKey + "!"), std::string("key=***!"));
    server.push(
        {401,
         std::string(R"({"error": {"message": "Incorrect API key provided: )") + kKey + R"("}})",
         {},
         0,
         false});
    try {
        client.complete(request());
        QFAIL("a 401 was accepted");
    } catch (const ChatError& e) {
        QVERIFY2(std::string(e.what()).find(kKey) == std::string::npos, e.what());
    }
}

QTEST_GUILESS_MAIN(TestChatClient)
#include "tst_chatclient.moc"
