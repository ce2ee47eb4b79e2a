// The input facet's methods: each forwards to the Workbench that owns the facet, where the
// work and its state live (workbench.cpp, workbench_session.cpp).
#include "session/input_facet.h"

#include "session/workbench.h"

namespace gw::ui {

Status InputFacet::open(const QStringList& paths, const sensors::TopicChoice& topics) { return wb_.open(paths, topics); }
const document::OpenedInput* InputFacet::opened() const { return wb_.input_ ? &*wb_.input_ : nullptr; }
int InputFacet::frameCount() const { return wb_.frameCount(); }
int InputFacet::frameIndex() const { return wb_.frameIndex_; }
double InputFacet::frameRateHz() const { return wb_.frameRateHz(); }
bool InputFacet::showFrame(int index) { return wb_.showFrame(index); }
bool InputFacet::perceiving() const { return wb_.perceiving(); }
Status InputFacet::openLive(const QString& url, const rosbridge::RosLiveSourceSettings& topics, LiveProtocol protocol) {
  return wb_.openLive(url, topics, protocol);
}
bool InputFacet::live() const { return wb_.live_.isOpen(); }
const transport::LiveFrameSource* InputFacet::liveSource() const { return wb_.live_.source(); }
Status InputFacet::saveSession(const QString& path) { return wb_.saveSession(path); }
QString InputFacet::sessionFile() const { return wb_.sessionFile_; }
void InputFacet::setDiscardConfirmation(std::function<bool(const QString&)> confirm) {
  wb_.confirmDiscard_ = std::move(confirm);
}
bool InputFacet::hasUnsentEdits() const { return wb_.hasUnsentEdits(); }
Status InputFacet::openSession(const QString& path) { return wb_.openSession(path); }
Status InputFacet::openArchivedSession(std::int64_t sessionId) { return wb_.openArchivedSession(sessionId); }
Result<std::vector<std::pair<std::int64_t, QString>>> InputFacet::archivedSessions() const {
  return wb_.archivedSessions();
}
QString InputFacet::archivePath() const { return wb_.archivePath(); }

}  // namespace gw::ui
