// The libcurl chat client against a real HTTP server on 127.0.0.1 that checks each request and
// answers from a script.

#include "engine/vlm/chatclient.h"
#include "tests/httpserver.h"

#include <QElapsedTimer>
#include <QTest>

#include <thread>

using namespace evlm::vlm;
using evlm::test::HttpResponse;
using evlm::test::HttpServer;

namespace {

const char* kKey = "sk-test-SECRET-1234567890";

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
    QVERIFY2(ms < 100, qPrintable(QString::number(ms)));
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

QTEST_GUILESS_MAIN(TestChatClient)
#include "tst_chatclient.moc"
