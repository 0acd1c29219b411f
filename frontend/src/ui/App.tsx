/** The app: who is logged in, and the page of the route. */
import { Alert, Center, Loader } from "@mantine/core";
import { useCallback, useEffect, useState } from "react";
import type { Me } from "@vizmo/shared-schema";
import { ApiError, errorText } from "../api/http";
import { me } from "../api/workspace";
import { LoginPage } from "./LoginPage";
import { navigate, useRoute } from "./navigation";
import { NavigatorPage } from "./navigator/NavigatorPage";
import { WorkspacePage } from "./WorkspacePage";
import { WorkspacesPage } from "./WorkspacesPage";

export function App() {
  const route = useRoute();
  const [user, setUser] = useState<Me | null | undefined>(undefined);
  const [failure, setFailure] = useState<string | null>(null);

  useEffect(() => {
    me().then(setUser, (error: unknown) => {
      // 401: not logged in; anything else: the server could not say who we are.
      if (error instanceof ApiError && error.status === 401) setUser(null);
      else setFailure(errorText(error));
    });
  }, []);

  const loggedIn = useCallback((who: Me, next: string | null) => {
    setUser(who);
    if (next) {
      history.replaceState(null, "", next);
      window.dispatchEvent(new PopStateEvent("popstate"));
    } else {
      navigate({ page: "workspaces" }, true);
    }
  }, []);

  const loggedOut = useCallback(() => {
    setUser(null);
    navigate({ page: "login", next: null });
  }, []);

  if (failure !== null) {
    return (
      <Center h="100%">
        <Alert color="red" title="The server did not answer">
          {failure}
        </Alert>
      </Center>
    );
  }
  if (user === undefined) {
    return (
      <Center h="100%">
        <Loader />
      </Center>
    );
  }
  if (route.page === "navigator") return <NavigatorPage campus={route.campus} me={user} />;
  if (user === null || route.page === "login") {
    const next = route.page === "login" ? route.next : location.pathname + location.search;
    return <LoginPage next={next === "/" ? null : next} onLoggedIn={loggedIn} />;
  }
  switch (route.page) {
    case "workspaces":
      return <WorkspacesPage me={user} onLoggedOut={loggedOut} />;
    case "workspace":
      return (
        <WorkspacePage key={route.id} id={route.id} opened={route.opened} me={user.user.username} />
      );
  }
}
