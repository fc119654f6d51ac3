#include "sleipnir/telemetry/foxglove_server.hpp"

#include <array>
#include <chrono>
#include <deque>
#include <future>
#include <optional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "sleipnir/core/error.hpp"

namespace sleipnir::telemetry {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using nlohmann::json;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";

const core::ParamTable<ViewOptions>& ViewOptions::params() {
  using O = ViewOptions;
  static const auto t = core::ParamTable<O>()
      .add(SLEIPNIR_PARAM(max_queued_kib), "KiB", 64, 1 << 20,
           "messages waiting for one viewer; a message that does not fit is dropped (the stack never waits)")
      .add(SLEIPNIR_PARAM(max_message_kib), "KiB", 1, 16384, "a viewer's message larger than this disconnects it")
      .add(SLEIPNIR_PARAM(max_messages_per_s), "1/s", 1, 100000, "a viewer sending more messages a second is disconnected")
      .add(SLEIPNIR_PARAM(send_buffer_kib), "KiB", 16, 65536, "the socket's send buffer to each viewer")
      .add(SLEIPNIR_PARAM(idle_timeout_s), "s", 1.0, 3600.0,
           "a viewer that neither sends nor answers pings for this long is disconnected");
  return t;
}

namespace {

struct Channel {
  ChannelSpec spec;
  int subscribers = 0;
  std::uint64_t last_ns = 0;
  std::shared_ptr<const std::string> last;  // the newest message of a latched channel
};

// A WebSocket message waiting to go: a JSON text, or a binary Message Data (opcode 1, the
// subscription id, the time, then the payload shared by every viewer).
struct Outgoing {
  bool binary = false;
  std::array<std::uint8_t, 13> header{};
  std::shared_ptr<const std::string> payload;
  std::size_t size() const { return (binary ? header.size() : 0) + payload->size(); }
};

Outgoing text_message(std::string text) {
  Outgoing o;
  o.payload = std::make_shared<const std::string>(std::move(text));
  return o;
}

Outgoing data_message(std::uint32_t subscription, std::uint64_t t_ns, std::shared_ptr<const std::string> payload) {
  Outgoing o;
  o.binary = true;
  o.header[0] = 0x01;
  for (int i = 0; i < 4; ++i) o.header[std::size_t(1 + i)] = std::uint8_t(subscription >> (8 * i));
  for (int i = 0; i < 8; ++i) o.header[std::size_t(5 + i)] = std::uint8_t(t_ns >> (8 * i));
  o.payload = std::move(payload);
  return o;
}

std::string status(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

json channel_json(std::uint32_t id, const ChannelSpec& c) {
  return {{"id", id},           {"topic", c.topic},       {"encoding", "json"},
          {"schemaName", c.schema_name}, {"schema", c.schema_json}, {"schemaEncoding", "jsonschema"}};
}

bool offers_subprotocol(std::string_view header) {
  while (!header.empty()) {
    const auto comma = header.find(',');
    auto token = header.substr(0, comma);
    while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
    while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
    if (token == kSubprotocol) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

class Session;

}  // namespace

struct FoxgloveServer::Impl {
  ViewOptions options;
  std::string name;
  asio::io_context ioc;
  tcp::acceptor acceptor{ioc};
  std::thread thread;

  mutable std::mutex mutex;  // channels, sessions and each session's subscriptions and queue
  std::vector<Channel> channels;  // id = index + 1
  std::vector<std::shared_ptr<Session>> sessions;
  ViewStats stats;
  std::function<void(const std::string&)> message_sink;
  std::mutex message_mutex;

  void message(const std::string& line) {
    std::lock_guard lock(message_mutex);
    if (message_sink) message_sink(line);
  }
  void accept();
  void remove(const std::shared_ptr<Session>& s, const std::string& why);
};

namespace {

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(FoxgloveServer::Impl& server, tcp::socket socket) : server_(server), ws_(std::move(socket)) {
    beast::error_code ec;
    const auto ep = beast::get_lowest_layer(ws_).socket().remote_endpoint(ec);
    peer_ = ec ? std::string("a viewer") : fmt::format("{}:{}", ep.address().to_string(), ep.port());
  }

  void start() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(16 * 1024);
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(10));
    http::async_read(ws_.next_layer(), buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_request(ec); });
  }

  // Called with server_.mutex held.
  bool open() const { return open_ && !closing_; }
  std::map<std::uint32_t, std::uint32_t>& subscriptions() { return subscriptions_; }
  /// Queues a data message unless the queue is full; true when queued.
  bool queue_data(Outgoing o) {
    if (queued_bytes_ + o.size() > std::size_t(server_.options.max_queued_kib) * 1024) return false;
    push(std::move(o));
    return true;
  }
  void push(Outgoing o) {
    queued_bytes_ += o.size();
    queue_.push_back(std::move(o));
    if (!writing_ && !kick_posted_) {
      kick_posted_ = true;
      asio::post(server_.ioc, [self = shared_from_this()] { self->kick(); });
    }
  }
  void shut() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }
  const std::string& peer() const { return peer_; }

 private:
  void on_request(beast::error_code ec) {
    if (ec) return server_.remove(shared_from_this(), fmt::format("{}: no WebSocket request ({})", peer_, ec.message()));
    auto req = parser_->release();
    if (!websocket::is_upgrade(req) || !offers_subprotocol(std::string_view(req[http::field::sec_websocket_protocol].data(), req[http::field::sec_websocket_protocol].size()))) {
      auto res = std::make_shared<http::response<http::string_body>>(http::status::bad_request, req.version());
      res->set(http::field::content_type, "text/plain");
      res->body() = std::string("sleipnir's live view speaks the Foxglove WebSocket protocol (") + kSubprotocol +
                    "): open it in Foxglove, Open connection, Foxglove WebSocket\n";
      res->prepare_payload();
      return http::async_write(ws_.next_layer(), *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
        self->shut();
        self->server_.remove(self, fmt::format("{}: refused, not a {} WebSocket request", self->peer_, kSubprotocol));
      });
    }
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(10);
    t.idle_timeout = std::chrono::milliseconds(std::llround(server_.options.idle_timeout_s * 1000.0));
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::sec_websocket_protocol, kSubprotocol); }));
    ws_.read_message_max(std::size_t(server_.options.max_message_kib) * 1024);
    ws_.auto_fragment(false);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
  }

  void on_accept(beast::error_code ec) {
    if (ec) return server_.remove(shared_from_this(), fmt::format("{}: WebSocket handshake failed ({})", peer_, ec.message()));
    {
      std::lock_guard lock(server_.mutex);
      open_ = true;
      ++server_.stats.connected;
      push(text_message(json{{"op", "serverInfo"},
                             {"name", server_.name},
                             {"capabilities", json::array()},
                             {"supportedEncodings", json::array()},
                             {"metadata", json::object()}}
                            .dump()));
      json channels = json::array();
      for (std::size_t i = 0; i < server_.channels.size(); ++i) channels.push_back(channel_json(std::uint32_t(i + 1), server_.channels[i].spec));
      push(text_message(json{{"op", "advertise"}, {"channels", channels}}.dump()));
    }
    server_.message(fmt::format("view: {} connected", peer_));
    window_start_ = std::chrono::steady_clock::now();
    read();
  }

  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == websocket::error::message_too_big) {
      refuse(fmt::format("a message larger than {} KiB", server_.options.max_message_kib));
      return;
    }
    if (ec) return server_.remove(shared_from_this(), fmt::format("{}: left ({})", peer_, ec.message()));
    const auto now = std::chrono::steady_clock::now();
    if (now - window_start_ >= std::chrono::seconds(1)) window_start_ = now, messages_in_window_ = 0;
    if (++messages_in_window_ > server_.options.max_messages_per_s) {
      refuse(fmt::format("more than {} messages a second", server_.options.max_messages_per_s));
      return;
    }
    const std::string text = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    if (!ws_.got_text()) return refuse("a binary message (this server advertises no clientPublish)");
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      return refuse("a message that is not a JSON object with an \"op\"");
    }
    const std::string op = j["op"];
    if (op == "subscribe") {
      if (!subscribe(j)) return;
    } else if (op == "unsubscribe") {
      if (!unsubscribe(j)) return;
    } else if (op == "advertise" || op == "unadvertise" || op == "getParameters" || op == "setParameters" ||
               op == "subscribeParameterUpdates" || op == "unsubscribeParameterUpdates" || op == "subscribeConnectionGraph" ||
               op == "unsubscribeConnectionGraph" || op == "fetchAsset" || op == "callService") {
      std::lock_guard lock(server_.mutex);
      push(text_message(status(1, "sleipnir's live view does not support \"" + op + "\"; ignored")));
    } else {
      return refuse("an unknown operation \"" + op.substr(0, 64) + "\"");
    }
    read();
  }

  bool subscribe(const json& j) {
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) return refuse("a subscribe without \"subscriptions\""), false;
    std::lock_guard lock(server_.mutex);
    for (const auto& s : j["subscriptions"]) {
      if (!s.is_object() || !s.contains("id") || !s["id"].is_number_unsigned() || !s.contains("channelId") ||
          !s["channelId"].is_number_unsigned()) {
        closing_locked("a subscription that is not {\"id\", \"channelId\"} with whole numbers");
        return false;
      }
      const auto id = s["id"].get<std::uint32_t>();
      const auto channel = s["channelId"].get<std::uint32_t>();
      if (channel == 0 || channel > server_.channels.size()) {
        push(text_message(status(1, fmt::format("no channel {}; subscription {} ignored", channel, id))));
        continue;
      }
      if (subscriptions_.count(id)) {
        push(text_message(status(1, fmt::format("subscription {} is taken; ignored", id))));
        continue;
      }
      subscriptions_[id] = channel;
      auto& c = server_.channels[channel - 1];
      ++c.subscribers;
      if (c.spec.latched && c.last) push(data_message(id, c.last_ns, c.last));
    }
    return true;
  }

  bool unsubscribe(const json& j) {
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      return refuse("an unsubscribe without \"subscriptionIds\""), false;
    }
    std::lock_guard lock(server_.mutex);
    for (const auto& id : j["subscriptionIds"]) {
      if (!id.is_number_unsigned()) {
        closing_locked("a subscription id that is not a whole number");
        return false;
      }
      const auto it = subscriptions_.find(id.get<std::uint32_t>());
      if (it == subscriptions_.end()) continue;
      --server_.channels[it->second - 1].subscribers;
      subscriptions_.erase(it);
    }
    return true;
  }

 public:
  /// Tells the viewer why, then closes (policy violation); the loop and the other viewers go on.
  void refuse(const std::string& why) {
    std::lock_guard lock(server_.mutex);
    closing_locked(why);
  }

 private:
  void closing_locked(const std::string& why) {
    if (closing_) return;
    closing_ = true;
    close_reason_ = why;
    ++server_.stats.disconnected_for_input;
    queue_.erase(std::remove_if(queue_.begin() + (writing_ ? 1 : 0), queue_.end(), [](const Outgoing& o) { return o.binary; }),
                 queue_.end());  // what it was waiting for is no longer sent
    push(text_message(status(2, "disconnected: you sent " + why)));
    asio::post(server_.ioc, [self = shared_from_this(), why] { self->server_.message(fmt::format("view: {} disconnected: it sent {}", self->peer_, why)); });
  }

  void kick() {
    Outgoing next;
    {
      std::lock_guard lock(server_.mutex);
      kick_posted_ = false;
      if (writing_) return;
      if (queue_.empty()) {
        if (closing_ && !close_sent_) {
          close_sent_ = true;
          websocket::close_reason reason(websocket::close_code::policy_error, close_reason_.substr(0, 120));
          ws_.async_close(reason, [self = shared_from_this()](beast::error_code) {
            self->server_.remove(self, "");
          });
        }
        return;
      }
      writing_ = true;
      next = queue_.front();
    }
    ws_.binary(next.binary);
    auto done = [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); };
    if (next.binary) {
      ws_.async_write(std::array<asio::const_buffer, 2>{asio::buffer(next.header), asio::buffer(*next.payload)}, std::move(done));
    } else {
      ws_.async_write(asio::buffer(*next.payload), std::move(done));
    }
    current_ = std::move(next);  // keeps the buffers alive until the write completes
  }

  void on_write(beast::error_code ec) {
    {
      std::lock_guard lock(server_.mutex);
      queued_bytes_ -= queue_.front().size();
      queue_.pop_front();
      writing_ = false;
      current_ = {};
    }
    if (ec) return server_.remove(shared_from_this(), fmt::format("{}: left ({})", peer_, ec.message()));
    kick();
  }

  FoxgloveServer::Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_, in_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::string peer_;
  std::chrono::steady_clock::time_point window_start_;
  int messages_in_window_ = 0;
  Outgoing current_;

  // Under server_.mutex.
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  std::deque<Outgoing> queue_;
  std::size_t queued_bytes_ = 0;
  bool open_ = false, closing_ = false, close_sent_ = false, writing_ = false, kick_posted_ = false;
  std::string close_reason_;

  friend struct sleipnir::telemetry::FoxgloveServer::Impl;
};

}  // namespace

void FoxgloveServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // closed: the server is stopping
    beast::error_code ignored;
    socket.set_option(asio::socket_base::send_buffer_size(options.send_buffer_kib * 1024), ignored);
    socket.set_option(tcp::no_delay(true), ignored);
    auto s = std::make_shared<Session>(*this, std::move(socket));
    {
      std::lock_guard lock(mutex);
      sessions.push_back(s);
    }
    s->start();
    accept();
  });
}

void FoxgloveServer::Impl::remove(const std::shared_ptr<Session>& s, const std::string& why) {
  bool was_open = false;
  {
    std::lock_guard lock(mutex);
    const auto it = std::find(sessions.begin(), sessions.end(), s);
    if (it == sessions.end()) return;
    sessions.erase(it);
    was_open = s->open_;
    for (const auto& [id, channel] : s->subscriptions_) --channels[channel - 1].subscribers;
    s->subscriptions_.clear();
    s->open_ = false;
  }
  s->shut();
  if (was_open && !why.empty()) message("view: " + why);
}

FoxgloveServer::FoxgloveServer(const std::string& address, ViewOptions options, std::string name)
    : impl_(std::make_shared<Impl>()) {
  impl_->options = options;
  impl_->name = std::move(name);
  // A port alone is the loopback's: nothing leaves this machine unless the user names an address.
  const bool port_only = !address.empty() && address.find_first_not_of("0123456789") == std::string::npos;
  const auto colon = address.rfind(':');
  std::string host = port_only ? "127.0.0.1" : colon == std::string::npos ? "" : address.substr(0, colon);
  const std::string port_text = port_only ? address : colon == std::string::npos ? "" : address.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  char* end = nullptr;
  const long port = port_text.empty() ? -1 : std::strtol(port_text.c_str(), &end, 10);
  if (host.empty() || port < 0 || port > 65535 || *end != '\0') {
    throw core::InputError(address, "", "expected HOST:PORT, e.g. 127.0.0.1:8765");
  }
  beast::error_code ec;
  tcp::endpoint endpoint;
  const auto ip = asio::ip::make_address(host, ec);
  if (!ec) {
    endpoint = tcp::endpoint(ip, std::uint16_t(port));
  } else {
    tcp::resolver resolver(impl_->ioc);
    const auto results = resolver.resolve(host, port_text, ec);
    if (ec || results.empty()) throw core::InputError(address, "", fmt::format("cannot resolve '{}': {}", host, ec.message()));
    endpoint = *results.begin();
  }
  auto& a = impl_->acceptor;
  a.open(endpoint.protocol(), ec);
  if (!ec) a.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(endpoint, ec);
  if (!ec) a.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw core::InputError(address, "", fmt::format("cannot listen: {}", ec.message()));
  impl_->accept();
  impl_->thread = std::thread([impl = impl_.get()] { impl->ioc.run(); });
}

FoxgloveServer::~FoxgloveServer() {
  std::promise<void> closed;
  asio::post(impl_->ioc, [impl = impl_.get(), &closed] {
    beast::error_code ec;
    impl->acceptor.close(ec);
    std::vector<std::shared_ptr<Session>> sessions;
    {
      std::lock_guard lock(impl->mutex);
      sessions = impl->sessions;
    }
    for (auto& s : sessions) s->shut();
    closed.set_value();
  });
  closed.get_future().wait_for(std::chrono::seconds(2));  // the network thread closed every socket
  impl_->ioc.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  std::lock_guard lock(impl_->mutex);
  impl_->sessions.clear();
}

std::uint32_t FoxgloveServer::advertise(const ChannelSpec& channel) {
  std::lock_guard lock(impl_->mutex);
  impl_->channels.push_back({channel, 0, 0, nullptr});
  const auto id = std::uint32_t(impl_->channels.size());
  const std::string text = json{{"op", "advertise"}, {"channels", json::array({channel_json(id, channel)})}}.dump();
  for (auto& s : impl_->sessions)
    if (s->open()) s->push(text_message(text));
  return id;
}

bool FoxgloveServer::wants(std::uint32_t channel) const {
  std::lock_guard lock(impl_->mutex);
  const auto& c = impl_->channels.at(channel - 1);
  return c.subscribers > 0 || c.spec.latched;
}

void FoxgloveServer::write(std::uint32_t channel, std::uint64_t log_time_ns, std::string_view json_text) {
  auto payload = std::make_shared<const std::string>(json_text);
  std::lock_guard lock(impl_->mutex);
  auto& c = impl_->channels.at(channel - 1);
  if (c.spec.latched) c.last = payload, c.last_ns = log_time_ns;
  if (c.subscribers == 0) return;
  for (auto& s : impl_->sessions) {
    if (!s->open()) continue;
    for (const auto& [id, ch] : s->subscriptions()) {
      if (ch != channel) continue;
      if (s->queue_data(data_message(id, log_time_ns, payload))) {
        ++impl_->stats.sent;
      } else {
        ++impl_->stats.dropped;
      }
    }
  }
}

std::string FoxgloveServer::address() const {
  beast::error_code ec;
  const auto ep = impl_->acceptor.local_endpoint(ec);
  if (ec) return "";
  return ep.address().is_v6() ? fmt::format("[{}]:{}", ep.address().to_string(), ep.port())
                              : fmt::format("{}:{}", ep.address().to_string(), ep.port());
}

std::uint16_t FoxgloveServer::port() const {
  beast::error_code ec;
  const auto ep = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

ViewStats FoxgloveServer::stats() const {
  std::lock_guard lock(impl_->mutex);
  ViewStats s = impl_->stats;
  s.viewers = 0;
  for (const auto& x : impl_->sessions) s.viewers += x->open() ? 1 : 0;
  for (const auto& c : impl_->channels) s.subscriptions += std::uint64_t(std::max(0, c.subscribers));
  return s;
}

void FoxgloveServer::on_message(std::function<void(const std::string&)> sink) {
  std::lock_guard lock(impl_->message_mutex);
  impl_->message_sink = std::move(sink);
}

}  // namespace sleipnir::telemetry
